// Shared by test_robustness.cpp (bad input) and test_robustness_runs.cpp (faults during runs).
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace surfdiff::test {

inline CommandResult cli(std::vector<std::string> args) {
  args.insert(args.begin(), surfdiff_binary());
  return run(args);
}

// The contract for bad input on the command line: exit status ≠ 0, not a signal, one line
// "surfdiff: error: <where>: <problem>" that names `where` and contains `problem`.
inline void expect_clean_failure(const CommandResult& r, const std::string& where, const std::string& problem,
                                 const std::string& what) {
  EXPECT_NE(r.exit_code, 0) << what << ": " << r.out;
  EXPECT_LT(r.exit_code, 128) << what << " died of a signal: " << r.out;
  EXPECT_EQ(r.out.rfind("surfdiff: error: ", 0), 0u) << what << ": " << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << what << ": " << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << what << ": " << r.out;
  EXPECT_NE(r.out.find(problem), std::string::npos) << what << ": " << r.out;
}

// Files in dir (recursively), temporaries included: what a failed run left behind.
inline std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path().string());
  return out;
}

}  // namespace surfdiff::test
