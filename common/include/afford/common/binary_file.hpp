// afford's binary files (stability maps, fusion snapshots): one container and one reader/writer
// of little-endian fields for all of them.
//
// A file is a 32-byte header and a payload:
//   char magic[8]  u32 version  u32 0 (reserved)  u64 payload bytes  u64 FNV-1a-64 of the payload
// It is written to "<file>.partial" and renamed, so a reader (or a crash mid-write) never sees
// half a file. read_file checks the magic, the version, the size and the checksum before a
// payload byte is decoded; the Reader then names the field and byte of any truncation.
// Little-endian on the x86-64 and ARM64 hosts afford runs on; the magic and the checksum catch a
// file from anywhere else.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "afford/common/geometry.hpp"

namespace afford::binary {

// What a kind of file is called and which layout this build reads.
struct Format {
  char magic[8];
  std::uint32_t version;
  const char* what;  // with its article, for messages: "an afford stability map"
  const char* hint;  // said when the version differs: "rebuild the map"
};

inline constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;

// A payload being written: fields appended in order.
class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  // u32 length, then the bytes.
  void put_string(std::string_view s);
  void put_bytes(const void* data, std::size_t size) { bytes_.append(static_cast<const char*>(data), size); }
  // Translation xyz then quaternion xyzw, 7 f64.
  void put_pose(const geometry::Pose3& X);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// A payload being read. Every failure throws InvalidInput starting with `where` (the file) and
// naming the field.
class Reader {
 public:
  Reader(std::string_view bytes, std::string where) : bytes_(bytes), where_(std::move(where)) {}

  template <class T>
  T get(std::string_view field) {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T), field), sizeof(T));
    return value;
  }
  // A finite f64.
  double number(std::string_view field);
  // A u32 count of items of at least `item_bytes` each, no more than `max` and no more than the
  // bytes left can hold (a corrupt count must not make the reader allocate).
  std::uint32_t count(std::string_view field, std::size_t item_bytes, std::uint32_t max);
  // A u32 length (at most `max_length`) and that many bytes.
  std::string string(std::string_view field, std::uint32_t max_length = 4096);
  // 7 finite f64 whose quaternion has unit norm: written from unit quaternions in double
  // precision, anything else is corruption.
  geometry::Pose3 pose(std::string_view field);
  // The next `size` bytes.
  const char* take(std::size_t size, std::string_view field);

  std::size_t offset() const { return at_; }
  std::size_t remaining() const { return bytes_.size() - at_; }
  // Throws unless every byte was read; `after` names what came last ("the last hypothesis").
  void expect_end(std::string_view after) const;
  // Throws InvalidInput("<where>: <message>").
  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::string_view bytes_;
  std::string where_;
  std::size_t at_ = 0;
};

// Writes header and payload to "<path>.partial", then renames it to `path`.
void write_file(const std::string& path, const Format& format, std::string_view payload);

// The checked payload of `path`: throws InvalidInput naming the file when it is missing, not of
// `format`, of another version, truncated, padded or corrupted.
std::string read_file(const std::string& path, const Format& format);

}  // namespace afford::binary
