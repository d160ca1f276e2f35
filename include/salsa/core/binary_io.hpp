// Little-endian binary records with a running FNV-1a 64 checksum (hash.hpp),
// written all-or-nothing (atomic_file.hpp): the building blocks of the policy,
// optimiser and trainer-state files (checkpoint.hpp, adamw.hpp, the trainers).
#pragma once

#include <bit>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <utility>

#include "salsa/core/atomic_file.hpp"
#include "salsa/core/hash.hpp"

namespace salsa {

static_assert(std::endian::native == std::endian::little,
              "salsa's binary files are little-endian; add byte swapping for this platform");

// Writes fields to a stream and hashes every byte written.
class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}
  // Raw bytes.
  void write_bytes(const void* data, std::size_t size);
  // One 32-bit unsigned integer.
  void write_u32(std::uint32_t v) { write_bytes(&v, sizeof v); }
  // One 64-bit unsigned integer.
  void write_u64(std::uint64_t v) { write_bytes(&v, sizeof v); }
  // One IEEE double.
  void write_f64(double v) { write_bytes(&v, sizeof v); }
  // The checksum of everything written so far (not itself hashed).
  void write_checksum();

 private:
  std::ostream& out_;
  std::uint64_t hash_ = kFnv1a64OffsetBasis;
};

// Reads fields from a stream, hashes them, and throws std::runtime_error
// "'SOURCE' is truncated: it ends inside the SECTION" when the stream ends early.
class BinaryReader {
 public:
  // `source` names the file in messages.
  BinaryReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}
  // Raw bytes of `section`.
  void read_bytes(void* data, std::size_t size, const char* section);
  // One 32-bit unsigned integer of `section`.
  std::uint32_t read_u32(const char* section);
  // One 64-bit unsigned integer of `section`.
  std::uint64_t read_u64(const char* section);
  // One IEEE double of `section`.
  double read_f64(const char* section);
  // Reads the stored checksum; throws "'SOURCE' is corrupt: checksum mismatch" unless equal.
  void verify_checksum();
  // Throws unless the stream is at its end ("N unexpected bytes after the checksum").
  void expect_end();
  // The name used in messages.
  const std::string& source() const { return source_; }
  // Throws std::runtime_error "'SOURCE' is corrupt: WHAT".
  [[noreturn]] void fail_corrupt(const std::string& what) const;

 private:
  std::istream& in_;
  std::string source_;
  std::uint64_t hash_ = kFnv1a64OffsetBasis;
};

}  // namespace salsa
