// Progress of a long run on stderr: a bar with rate and ETA on a terminal, plain lines otherwise.
#pragma once

#include <cstdio>
#include <string>

namespace surfdiff {

class Progress {
public:
  // total units to do, of which `already` were done before this run (resume).
  Progress(std::size_t total, std::size_t already, std::string unit = "pairs", std::FILE* out = stderr);
  void update(std::size_t done_this_run, std::size_t failed);
  // Text added to every line from now on (the ensemble's pairs per device, say).
  void set_note(std::string note) { note_ = std::move(note); }
  void finish();

private:
  std::size_t total_, already_;
  std::string unit_;
  std::FILE* out_;
  bool tty_;
  double start_, last_print_ = -1e9;
  std::size_t last_done_ = 0, failed_ = 0, last_printed_ = std::size_t(-1);
  std::string note_;
  void print(std::size_t done, bool final_line);
};

}  // namespace surfdiff
