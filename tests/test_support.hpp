// Helpers shared by the tests: paths to the shared data, scratch dirs, running the CLI.
#pragma once

#include <string>
#include <vector>

namespace surfdiff::test {

// Path of a file under ../shared/data, e.g. data("calb/1tca.pdb"). Fails the test if missing.
std::string data(const std::string& relative);
// A fresh, empty scratch directory for one test (under the build tree, one folder per process).
std::string scratch_dir(const std::string& name);
// The surfdiff binary built with the tests.
std::string surfdiff_binary();
// The Debian python3 (for Biopython, gemmi, numpy references).
std::string python3();

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};
// Runs argv (no shell) and captures its output.
CommandResult run(const std::vector<std::string>& argv);
bool file_exists(const std::string& path);
void write_file(const std::string& path, const std::string& content);
std::string read_file(const std::string& path);

}  // namespace surfdiff::test
