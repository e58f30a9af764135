// Running an external program without a shell: argv, working directory, timeout, captured output.
#pragma once

#include <string>
#include <vector>

namespace surfdiff {

struct SubprocessOptions {
  std::string working_directory;  // empty: the current one
  double timeout_s = 0;           // s; 0 or less: no limit. On expiry the child's process group is killed (SIGKILL)
  std::size_t max_output_bytes = 16u << 20;  // per stream; the rest is read and dropped
};

struct SubprocessResult {
  int exit_code = -1;       // the program's exit status; -1 when it did not exit normally
  int signal = 0;           // the signal that ended it (SIGKILL after a timeout), else 0
  bool timed_out = false;
  std::string start_error;  // non-empty when the program could not be started (e.g. not found)
  std::string out, err;     // captured stdout and stderr
  double seconds = 0;       // wall time
  bool ok() const { return start_error.empty() && !timed_out && signal == 0 && exit_code == 0; }
};

// Runs argv[0] (looked up in PATH when it has no '/') with argv, stdin from /dev/null, in its
// own process group so that a timeout also ends its children. Never throws for a failing
// program: failures are in the result. Throws std::runtime_error for an empty argv or when the
// system refuses pipes or fork.
SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& options = {});

// One line summarising a failed run for an error message: how it ended, then the lines of its
// stderr (else stdout) that report errors (or its last lines), joined by " | ".
std::string describe_failure(const std::string& program, const SubprocessResult& result, std::size_t max_lines = 4);

}  // namespace surfdiff
