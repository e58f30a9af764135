// Helpers shared by the tests: paths to the shared data, scratch dirs, running the CLI.
#pragma once

#include <functional>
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

// The lines of a text without their newlines, and lines joined again, each ending in one.
std::vector<std::string> lines_of(const std::string& text);
std::string join_lines(const std::vector<std::string>& lines);
// Whether a PDB line is an ATOM or HETATM record.
bool is_atom_line(const std::string& line);
// Runs f, which must throw an InputError for `where` whose one-line message contains `problem`;
// returns the message (empty, and the test failed, otherwise).
std::string expect_input_error(const std::function<void()>& f, const std::string& where, const std::string& problem);

}  // namespace surfdiff::test
