// What every benchmark binary shares: the median of a round's measurements and a main() that
// turns an exception into one line and exit status 1.
#pragma once

#include <algorithm>
#include <cstdio>
#include <exception>
#include <vector>

namespace hogel::bench {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

inline int Main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
}

}  // namespace hogel::bench
