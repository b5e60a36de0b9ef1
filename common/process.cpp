#include "common/process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>

extern char** environ;

namespace hogel {

ProgramResult RunProgram(const std::vector<std::string>& argv) {
  ProgramResult result;
  int out[2];
  if (argv.empty() || ::pipe2(out, O_CLOEXEC) != 0) return result;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_adddup2(&actions, out[1], 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  if (err != 0) {
    ::close(out[0]);
    return result;
  }
  char buf[4096];
  for (;;) {
    ssize_t n = ::read(out[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    result.output.append(buf, size_t(n));
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // posix_spawnp reports a missing program as exit code 127 from the child.
  result.started = !(WIFEXITED(status) && WEXITSTATUS(status) == 127 && result.output.empty());
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

namespace {

void WriteAllOrDie(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(3);
    data += n;
    size -= size_t(n);
  }
}

}  // namespace

IsolatedResult RunIsolated(const std::function<std::string()>& work) {
  IsolatedResult result;
  int pipe[2];
  if (::pipe2(pipe, O_CLOEXEC) != 0) {
    result.bytes = std::string("cannot create a pipe: ") + std::strerror(errno);
    result.outcome = IsolatedResult::Outcome::kThrew;
    return result;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child goes with its parent: a run stopped at once (Ctrl-C before it writes anything)
    // leaves no import behind.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::close(pipe[0]);
    std::string out;
    char tag = 'R';
    try {
      out = work();
    } catch (const std::exception& e) {
      tag = 'E';
      out = e.what();
    } catch (...) {
      tag = 'E';
      out = "an unknown exception";
    }
    WriteAllOrDie(pipe[1], &tag, 1);
    WriteAllOrDie(pipe[1], out.data(), out.size());
    ::_exit(0);
  }
  ::close(pipe[1]);
  if (pid < 0) {
    ::close(pipe[0]);
    result.bytes = std::string("cannot start a process: ") + std::strerror(errno);
    result.outcome = IsolatedResult::Outcome::kThrew;
    return result;
  }
  std::string got;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(pipe[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got.append(buf, size_t(n));
  }
  ::close(pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !got.empty()) {
    result.outcome =
        got[0] == 'R' ? IsolatedResult::Outcome::kReturned : IsolatedResult::Outcome::kThrew;
    result.bytes = got.substr(1);
    return result;
  }
  result.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + result.signal;
  return result;
}

}  // namespace hogel
