#include "common/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

extern char** environ;

namespace hogel {
namespace {

enum class Lookup { kPath, kExact };
enum class Stderr { kWithStdout, kDiscarded };

struct Spawned {
  pid_t pid = -1;
  int out = -1;   // the read end of the program's stdout
  int error = 0;  // why it did not start (an errno value)
};

// Starts argv[0] with stdin from /dev/null and stdout on a pipe; pid -1 when it cannot start.
Spawned Spawn(const std::vector<std::string>& argv, Lookup lookup, Stderr err) {
  Spawned s;
  int out[2];
  if (argv.empty() || ::pipe2(out, O_CLOEXEC) != 0) {
    s.error = argv.empty() ? EINVAL : errno;
    return s;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  if (err == Stderr::kWithStdout) {
    posix_spawn_file_actions_adddup2(&actions, out[1], 2);
  } else {
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int failed = lookup == Lookup::kPath
                         ? posix_spawnp(&s.pid, args[0], &actions, nullptr, args.data(), environ)
                         : posix_spawn(&s.pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  if (failed != 0) {
    ::close(out[0]);
    s.pid = -1;
    s.error = failed;
    return s;
  }
  s.out = out[0];
  return s;
}

// Everything the program writes to its stdout until it closes it; then waits for it and returns
// its wait status.
int Collect(const Spawned& s, std::string* output) {
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(s.out, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    output->append(buf, size_t(n));
  }
  ::close(s.out);
  int status = 0;
  while (::waitpid(s.pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

ProgramResult RunProgram(const std::vector<std::string>& argv) {
  ProgramResult result;
  const Spawned s = Spawn(argv, Lookup::kPath, Stderr::kWithStdout);
  if (s.pid < 0) return result;
  const int status = Collect(s, &result.output);
  // posix_spawnp reports a missing program as exit code 127 from the child.
  result.started = !(WIFEXITED(status) && WEXITSTATUS(status) == 127 && result.output.empty());
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

HelperResult RunHelper(const std::string& path, const std::vector<std::string>& args) {
  HelperResult result;
  std::vector<std::string> argv{path};
  argv.insert(argv.end(), args.begin(), args.end());
  const Spawned s = Spawn(argv, Lookup::kExact, Stderr::kDiscarded);
  if (s.pid < 0) {
    result.outcome = HelperResult::Outcome::kRefused;
    result.bytes = "cannot start " + path + ": " + std::strerror(s.error);
    return result;
  }
  std::string got;
  const int status = Collect(s, &got);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !got.empty() &&
      (got[0] == 'R' || got[0] == 'E')) {
    result.outcome =
        got[0] == 'R' ? HelperResult::Outcome::kReturned : HelperResult::Outcome::kRefused;
    result.bytes = got.substr(1);
    return result;
  }
  result.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + result.signal;
  return result;
}

namespace {

void WriteAll(const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(1, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(3);  // the reader went away: nobody to answer
    data += n;
    size -= size_t(n);
  }
}

}  // namespace

void WriteHelperAnswer(char tag, const std::string& bytes) {
  WriteAll(&tag, 1);  // not prepended: a large mesh is not copied to add one byte
  WriteAll(bytes.data(), bytes.size());
}

bool DieWithParent(long parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  return long(::getppid()) == parent;
}

}  // namespace hogel
