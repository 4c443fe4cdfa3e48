// FNV-1a, 64 bit: the checksum of afford's binary files (stability maps, fusion snapshots), the
// robot model's fingerprint and stable colours by name. Not for security.
#pragma once

#include <cstddef>
#include <cstdint>

namespace afford {

constexpr std::uint64_t kFnv1a64Offset = 14695981039346656037ull;

// `hash` continues an earlier one (FNV-1a over the concatenation).
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash = kFnv1a64Offset);

}  // namespace afford
