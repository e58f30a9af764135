#include "nodes/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace surfdiff {

namespace {

using Clock = std::chrono::steady_clock;

// What the child reports through the close-on-exec pipe when it cannot exec.
struct StartFailure {
  int stage;  // 1: chdir, 2: exec
  int error;  // errno
};

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

struct Fds {
  int out[2] = {-1, -1}, err[2] = {-1, -1}, status[2] = {-1, -1}, null_in = -1;
  ~Fds() {
    for (int* p : {out, err, status}) { close_fd(p[0]); close_fd(p[1]); }
    close_fd(null_in);
  }
};

// Reads what is available on fd into s (up to limit bytes kept); false at EOF or error.
bool drain(int fd, std::string& s, std::size_t limit) {
  char buf[8192];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n < 0) return errno == EINTR || errno == EAGAIN;
  if (n == 0) return false;
  const std::size_t keep = s.size() < limit ? std::min<std::size_t>(std::size_t(n), limit - s.size()) : 0;
  s.append(buf, keep);
  return true;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Lines of a Python traceback that say where, not what ("File ...", "raise ...", "^^^^", a bare
// "RuntimeError"): the message lines around them are kept.
bool is_traceback_noise(const std::string& line) {
  if (line.rfind("Traceback", 0) == 0 || line.rfind("File \"", 0) == 0 || line.rfind("raise ", 0) == 0) return true;
  if (line.find_first_not_of("^~ ") == std::string::npos) return true;
  const bool one_word = line.find_first_of(" :") == std::string::npos;
  auto ends_with = [&](const char* w) {
    const std::size_t n = std::strlen(w);
    return line.size() >= n && line.compare(line.size() - n, n, w) == 0;
  };
  return one_word && (ends_with("Error") || ends_with("Exception"));
}

}  // namespace

SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& options) {
  if (argv.empty() || argv[0].empty()) throw std::runtime_error("run_subprocess: empty command");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const char* wd = options.working_directory.empty() ? nullptr : options.working_directory.c_str();

  Fds fds;
  if (::pipe2(fds.out, O_CLOEXEC) != 0 || ::pipe2(fds.err, O_CLOEXEC) != 0 ||
      ::pipe2(fds.status, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("run_subprocess: pipe: ") + std::strerror(errno));
  fds.null_in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (fds.null_in < 0) throw std::runtime_error(std::string("run_subprocess: /dev/null: ") + std::strerror(errno));

  SubprocessResult result;
  const Clock::time_point start = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("run_subprocess: fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: only async-signal-safe calls from here to exec.
    ::setpgid(0, 0);
    StartFailure failure{0, 0};
    if (wd && ::chdir(wd) != 0) {
      failure = {1, errno};
    } else {
      ::dup2(fds.null_in, 0);
      ::dup2(fds.out[1], 1);
      ::dup2(fds.err[1], 2);
      ::execvp(args[0], args.data());
      failure = {2, errno};
    }
    ssize_t ignored = ::write(fds.status[1], &failure, sizeof failure);
    (void)ignored;
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here, so that a kill before the child runs reaches its group
  close_fd(fds.out[1]);
  close_fd(fds.err[1]);
  close_fd(fds.status[1]);

  // The status pipe closes on a successful exec and carries a StartFailure otherwise.
  StartFailure failure{0, 0};
  ssize_t got;
  do got = ::read(fds.status[0], &failure, sizeof failure); while (got < 0 && errno == EINTR);
  if (got == ssize_t(sizeof failure)) {
    int status;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    result.start_error = failure.stage == 1
        ? "cannot enter working directory '" + options.working_directory + "': " + std::strerror(failure.error)
        : "cannot start '" + argv[0] + "': " + std::strerror(failure.error);
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
  }

  const bool limited = options.timeout_s > 0;
  const Clock::time_point deadline =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limited ? options.timeout_s : 0));
  Clock::time_point give_up = Clock::time_point::max();  // stop reading this long after a kill
  bool open_out = true, open_err = true;
  while (open_out || open_err) {
    int wait_ms = -1;
    const Clock::time_point now = Clock::now();
    if (limited && !result.timed_out) {
      if (now >= deadline) {
        ::kill(-pid, SIGKILL);
        ::kill(pid, SIGKILL);
        result.timed_out = true;
        give_up = now + std::chrono::seconds(2);
      } else {
        wait_ms = int(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count()) + 1;
      }
    }
    if (result.timed_out) {
      if (now >= give_up) break;  // a descendant outside the group still holds a pipe
      wait_ms = int(std::chrono::duration_cast<std::chrono::milliseconds>(give_up - now).count()) + 1;
    }
    pollfd pfd[2];
    int n = 0;
    if (open_out) pfd[n++] = {fds.out[0], POLLIN, 0};
    if (open_err) pfd[n++] = {fds.err[0], POLLIN, 0};
    const int ready = ::poll(pfd, nfds_t(n), wait_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < n; ++i) {
      if (!(pfd[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const bool is_out = pfd[i].fd == fds.out[0];
      if (!drain(pfd[i].fd, is_out ? result.out : result.err, options.max_output_bytes))
        (is_out ? open_out : open_err) = false;
    }
  }

  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
  }
  return result;
}

std::string describe_failure(const std::string& program, const SubprocessResult& r, std::size_t max_lines) {
  std::ostringstream how;
  if (!r.start_error.empty()) {
    how << r.start_error;
  } else if (r.timed_out) {
    how << "timed out after " << r.seconds << " s and was killed";
  } else if (r.signal != 0) {
    how << "killed by signal " << r.signal << " (" << strsignal(r.signal) << ")";
  } else {
    how << "exit status " << r.exit_code;
  }
  const std::string& text = r.err.find_first_not_of(" \t\r\n") != std::string::npos ? r.err : r.out;
  std::vector<std::string> lines, flagged;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    line = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
    if (is_traceback_noise(line)) continue;
    if (line.size() > 200) line = line.substr(0, 200) + "...";
    lines.push_back(line);
    const std::string l = lower(line);
    for (const char* key : {"error", "critical", "fatal", "assert", "fail", "abort", "cannot", "unable"})
      if (l.find(key) != std::string::npos) { flagged.push_back(line); break; }
  }
  const std::vector<std::string>& chosen = flagged.empty() ? lines : flagged;
  std::string msg = program + ": " + how.str();
  const std::size_t first = chosen.size() > max_lines ? chosen.size() - max_lines : 0;
  for (std::size_t i = first; i < chosen.size(); ++i) msg += (i == first ? ": " : " | ") + chosen[i];
  return msg;
}

}  // namespace surfdiff
