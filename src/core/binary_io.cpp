#include "salsa/core/binary_io.hpp"

#include <sstream>
#include <stdexcept>

namespace salsa {

void BinaryWriter::write_bytes(const void* data, std::size_t size) {
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  hash_ = fnv1a64(data, size, hash_);
}

void BinaryWriter::write_checksum() {
  const std::uint64_t h = hash_;
  out_.write(reinterpret_cast<const char*>(&h), sizeof h);
}

void BinaryReader::read_bytes(void* data, std::size_t size, const char* section) {
  in_.read(static_cast<char*>(data), static_cast<std::streamsize>(size));
  const auto got = static_cast<std::size_t>(in_.gcount());
  if (got != size) {
    std::ostringstream msg;
    msg << "'" << source_ << "' is truncated: it ends inside the " << section << " (read " << got << " of "
        << size << " bytes)";
    throw std::runtime_error(msg.str());
  }
  hash_ = fnv1a64(data, size, hash_);
}

std::uint32_t BinaryReader::read_u32(const char* section) {
  std::uint32_t v = 0;
  read_bytes(&v, sizeof v, section);
  return v;
}

std::uint64_t BinaryReader::read_u64(const char* section) {
  std::uint64_t v = 0;
  read_bytes(&v, sizeof v, section);
  return v;
}

double BinaryReader::read_f64(const char* section) {
  double v = 0;
  read_bytes(&v, sizeof v, section);
  return v;
}

void BinaryReader::verify_checksum() {
  const std::uint64_t computed = hash_;
  const std::uint64_t stored = read_u64("checksum");
  if (stored != computed) {
    std::ostringstream msg;
    msg << "checksum mismatch (stored " << std::hex << stored << ", computed " << computed
        << "): the file was damaged after it was written";
    fail_corrupt(msg.str());
  }
}

void BinaryReader::expect_end() {
  std::size_t extra = 0;
  while (in_.get() != std::char_traits<char>::eof()) ++extra;
  if (extra > 0) fail_corrupt(std::to_string(extra) + " unexpected bytes after the checksum");
}

void BinaryReader::fail_corrupt(const std::string& what) const {
  throw std::runtime_error("'" + source_ + "' is corrupt: " + what);
}

}  // namespace salsa
