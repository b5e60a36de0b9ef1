// Errors that reach the user. Every message carries its context: the file and line of the input
// that is wrong, the bad value and what was expected. Input problems are collected and reported all
// at once (InputError); anything else is a RuntimeError with one message.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hogel {

// One problem in one input file. line/column are 1-based; 0 means "the file as a whole".
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string message;

  std::string Format() const;  // "file:line:column: message"
};

// A list of diagnostics, filled while reading an input and thrown once at the end.
class Diagnostics {
 public:
  void Add(std::string file, int line, int column, std::string message);
  bool Empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& Items() const { return items_; }
  // Throws InputError if anything was added.
  void ThrowIfAny() const;

 private:
  std::vector<Diagnostic> items_;
};

// Bad input (job, profile, mesh, ...). what() holds every diagnostic, one per line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  InputError(std::string file, std::string message);
  const std::vector<Diagnostic>& Items() const { return items_; }

 private:
  InputError(std::vector<Diagnostic> one_line_diagnostics, int);
  std::vector<Diagnostic> items_;
};

// A failure while running (I/O, out of memory budget, ...): one message with its context.
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hogel
