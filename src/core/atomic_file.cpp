#include "salsa/core/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace salsa {

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  tmp_path_ = path_;
  tmp_path_ += ".tmp";
  out_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    throw std::runtime_error("cannot write '" + tmp_path_.string() + "': " + std::strerror(errno) +
                             " (does the folder exist?)");
  }
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(tmp_path_, ec);  // best effort; a destructor must not throw
}

void AtomicFile::commit() {
  if (committed_) {
    throw std::logic_error("AtomicFile for '" + path_.string() + "': commit() called twice");
  }
  out_.flush();
  const bool written = out_.good();
  out_.close();
  std::error_code ec;
  if (!written || out_.fail()) {
    std::filesystem::remove(tmp_path_, ec);
    throw std::runtime_error("writing '" + tmp_path_.string() + "' failed (disk full or removed?); '" +
                             path_.string() + "' was not written");
  }
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec) {
    const std::string reason = ec.message();
    std::filesystem::remove(tmp_path_, ec);
    throw std::runtime_error("cannot rename '" + tmp_path_.string() + "' to '" + path_.string() +
                             "': " + reason);
  }
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write) {
  AtomicFile file(path);
  write(file.stream());
  file.commit();
}

std::ifstream open_for_reading(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot open '" + path.string() + "': " + std::strerror(errno));
  }
  return in;
}

}  // namespace salsa
