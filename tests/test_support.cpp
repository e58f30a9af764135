#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nodes/error.hpp"

namespace fs = std::filesystem;

namespace surfdiff::test {

std::string data(const std::string& relative) {
  const std::string path = std::string(SURFDIFF_SHARED_DATA) + "/" + relative;
  if (!fs::exists(path)) ADD_FAILURE() << "shared test data missing: " << path;
  return path;
}

std::string scratch_dir(const std::string& name) {
  // ctest runs every test case as its own process, several at once: a directory per process
  // keeps one case from clearing another's files (e.g. a shared APBS cache) mid-run.
  const fs::path dir = fs::path(SURFDIFF_TEST_SCRATCH) / ("p" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string surfdiff_binary() { return SURFDIFF_BINARY; }
std::string python3() { return SURFDIFF_PYTHON3; }

CommandResult run(const std::vector<std::string>& argv) {
  CommandResult r;
  int pipefd[2];
  if (pipe(pipefd) != 0) return r;
  pid_t pid = fork();
  if (pid == 0) {
    dup2(pipefd[1], 1);
    dup2(pipefd[1], 2);
    close(pipefd[0]);
    close(pipefd[1]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(pipefd[1]);
  std::array<char, 4096> buf;
  ssize_t n;
  while ((n = read(pipefd[0], buf.data(), buf.size())) > 0) r.out.append(buf.data(), std::size_t(n));
  close(pipefd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

bool file_exists(const std::string& path) { return fs::exists(path); }

void write_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

bool is_atom_line(const std::string& l) { return l.rfind("ATOM", 0) == 0 || l.rfind("HETATM", 0) == 0; }

std::string expect_input_error(const std::function<void()>& f, const std::string& where, const std::string& problem) {
  try {
    f();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no error for " << where;
  return {};
}

}  // namespace surfdiff::test
