// The error every node throws for bad input: a one-line message naming the file or option.
#pragma once

#include <stdexcept>
#include <string>

namespace surfdiff {

// what() is "<where>: <problem>", where is a path or an option such as "--spacing".
class InputError : public std::runtime_error {
public:
  InputError(const std::string& where, const std::string& problem)
      : std::runtime_error(where + ": " + problem), where_(where), problem_(problem) {}
  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }

private:
  std::string where_, problem_;
};

}  // namespace surfdiff
