#include "apnav/isolated.hpp"

#include <fmt/format.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>

#include "apnav/error.hpp"

// The sanitizers reserve terabytes of address space for their shadow memory: no RLIMIT_AS under them.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define APNAV_SANITIZER_SHADOW 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define APNAV_SANITIZER_SHADOW 1
#endif
#endif

namespace apnav {
namespace {

void write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ::ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

[[noreturn]] void child(int fd, const std::function<std::string()>& work, const IsolatedLimits& limits) {
  // A crash ends the child by its signal, not by a handler inherited from the parent (a fuzzer's,
  // a sanitizer's), and the alarm kills it.
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) ::signal(s, SIG_DFL);
#ifndef APNAV_SANITIZER_SHADOW
  const rlimit mem{limits.memory_bytes, limits.memory_bytes};
  ::setrlimit(RLIMIT_AS, &mem);
#endif
  itimerval t{};
  t.it_value.tv_sec = static_cast<time_t>(limits.seconds);
  t.it_value.tv_usec = static_cast<suseconds_t>((limits.seconds - std::floor(limits.seconds)) * 1e6);
  ::setitimer(ITIMER_REAL, &t, nullptr);
  char tag = 'O';
  std::string out;
  try {
    out = work();
  } catch (const std::bad_alloc&) {
    tag = 'E';
    out = fmt::format("ran out of memory (limit {:.1f} GiB)", static_cast<double>(limits.memory_bytes) / (1u << 30));
  } catch (const std::exception& e) {
    tag = 'E';
    out = e.what();
  } catch (...) {
    tag = 'E';
    out = "an unknown exception";
  }
  write_all(fd, &tag, 1);
  write_all(fd, out.data(), out.size());
  ::close(fd);
  ::_exit(tag == 'O' ? 0 : 1);
}

}  // namespace

std::string IsolatedResult::describe(const IsolatedLimits& limits) const {
  switch (status) {
    case Status::kOk: return "succeeded";
    case Status::kError: return payload;
    case Status::kTimedOut: return fmt::format("ran past its {:g} s limit", limits.seconds);
    case Status::kCrashed:
      return signal != 0 ? fmt::format("was killed by signal {} ({})", signal, ::strsignal(signal))
                         : std::string("exited with a failure");
  }
  return "?";
}

IsolatedResult run_isolated(const std::function<std::string()>& work, const IsolatedLimits& limits) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(fmt::format("cannot create a pipe ({})", std::strerror(errno)));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(fmt::format("cannot start a child process ({})", std::strerror(errno)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child(fds[1], work, limits);
  }
  ::close(fds[1]);
  std::string bytes;
  char buf[1 << 16];
  for (;;) {
    const ::ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  IsolatedResult r;
  if (WIFEXITED(status) && !bytes.empty() && (bytes[0] == 'O' || bytes[0] == 'E') &&
      WEXITSTATUS(status) == (bytes[0] == 'O' ? 0 : 1)) {
    r.status = bytes[0] == 'O' ? IsolatedResult::Status::kOk : IsolatedResult::Status::kError;
    r.payload = bytes.substr(1);
  } else if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM) {
    r.status = IsolatedResult::Status::kTimedOut;
  } else {
    r.status = IsolatedResult::Status::kCrashed;
    r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }
  return r;
}

}  // namespace apnav
