#include "nodes/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "nodes/error.hpp"

namespace surfdiff {

AtomicFile::AtomicFile(const std::string& path, bool binary)
    : path_(path), tmp_(path + ".tmp-" + std::to_string(::getpid())) {
  out_.open(tmp_, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!out_)
    throw InputError(path, std::string("cannot create output file (") + std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = bool(out_);
  out_.close();
  if (!ok || out_.fail()) {
    std::remove(tmp_.c_str());
    committed_ = true;
    throw InputError(path_, "writing failed (disk full or not writable?)");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp_.c_str());
    committed_ = true;
    throw InputError(path_, std::string("cannot rename the finished file into place (") +
                                std::strerror(err) + ")");
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  AtomicFile f(path, true);
  f.stream() << text;
  f.commit();
}

}  // namespace surfdiff
