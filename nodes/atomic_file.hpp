// Output files that appear whole or not at all: written under a temporary name, then renamed.
#pragma once

#include <fstream>
#include <string>

namespace surfdiff {

class AtomicFile {
public:
  // Opens "<path>.tmp-<pid>" beside path; throws InputError(path, ...) when it cannot.
  explicit AtomicFile(const std::string& path, bool binary = true);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, checks every write succeeded (a full disk throws here), renames onto path.
  void commit();

private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes text to path atomically.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace surfdiff
