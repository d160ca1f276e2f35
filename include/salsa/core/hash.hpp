// FNV-1a 64 (Fowler-Noll-Vo), the one non-cryptographic hash of salsa: the
// checksum of the binary files (binary_io.hpp), the replay check of the NLopt
// search and the input digests of `salsa reproduce`.
#pragma once

#include <cstddef>
#include <cstdint>

namespace salsa {

// [-] FNV-1a 64 offset basis: the hash of no bytes.
inline constexpr std::uint64_t kFnv1a64OffsetBasis = 14695981039346656037ull;
// [-] FNV-1a 64 prime.
inline constexpr std::uint64_t kFnv1a64Prime = 1099511628211ull;

// FNV-1a 64 of `size` bytes at `data`, continuing from `hash` (default: the
// offset basis, i.e. a fresh hash), so that hashing in pieces equals hashing at once.
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash = kFnv1a64OffsetBasis);

}  // namespace salsa
