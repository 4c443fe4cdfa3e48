#include "afford/common/binary_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/common/hash.hpp"

namespace afford::binary {

void Writer::put_string(std::string_view s) {
  put(static_cast<std::uint32_t>(s.size()));
  bytes_.append(s.data(), s.size());
}

void Writer::put_pose(const geometry::Pose3& X) {
  const Eigen::Vector3d& t = X.translation();
  const Eigen::Quaterniond& q = X.rotation();
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) put(v);
}

void Reader::fail(const std::string& message) const { throw InvalidInput(where_ + ": " + message); }

const char* Reader::take(std::size_t size, std::string_view field) {
  if (size > remaining()) {
    fail(fmt::format("truncated: {} ends at byte {}, {} needs {} more", field, bytes_.size(), field,
                     size - remaining()));
  }
  const char* p = bytes_.data() + at_;
  at_ += size;
  return p;
}

double Reader::number(std::string_view field) {
  const double v = get<double>(field);
  if (!std::isfinite(v)) fail(fmt::format("{} is not finite ({})", field, v));
  return v;
}

std::uint32_t Reader::count(std::string_view field, std::size_t item_bytes, std::uint32_t max) {
  const auto n = get<std::uint32_t>(field);
  if (n > max || static_cast<std::uint64_t>(n) * item_bytes > remaining()) {
    fail(
        fmt::format("{} = {} does not fit the file (at most {}, {} bytes left)", field, n, max, remaining()));
  }
  return n;
}

std::string Reader::string(std::string_view field, std::uint32_t max_length) {
  const std::uint32_t n = count(fmt::format("{} length", field), 1, max_length);
  return std::string(take(n, field), n);
}

geometry::Pose3 Reader::pose(std::string_view field) {
  double v[7];
  for (double& x : v) x = number(field);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > 1e-9) {
    fail(fmt::format("{} rotation is not a unit quaternion (norm {})", field, q.norm()));
  }
  return geometry::Pose3(q, Eigen::Vector3d(v[0], v[1], v[2]));
}

void Reader::expect_end(std::string_view after) const {
  if (remaining() != 0) fail(fmt::format("{} unexpected bytes after {}", remaining(), after));
}

void write_file(const std::string& path, const Format& format, std::string_view payload) {
  Writer header;
  header.put_bytes(format.magic, sizeof format.magic);
  header.put(format.version);
  header.put(std::uint32_t{0});
  header.put(static_cast<std::uint64_t>(payload.size()));
  header.put(fnv1a64(payload.data(), payload.size()));

  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw InvalidInput(fmt::format("{}: cannot open for writing", partial));
    out.write(header.bytes().data(), static_cast<std::streamsize>(header.bytes().size()));
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    if (!out) throw InvalidInput(fmt::format("{}: write failed (disk full?)", partial));
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw InvalidInput(fmt::format("{}: cannot replace it with {}: {}", path, partial, ec.message()));
}

std::string read_file(const std::string& path, const Format& format) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(fmt::format("{}: cannot open (no such file, or not readable)", path));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string_view magic(format.magic, sizeof format.magic);
  if (bytes.size() < sizeof format.magic || std::string_view(bytes).substr(0, magic.size()) != magic) {
    throw InvalidInput(fmt::format("{}: not {} (no {} header)", path, format.what, printable(magic)));
  }
  Reader header(bytes, path);
  header.take(sizeof format.magic, "magic");
  const auto version = header.get<std::uint32_t>("version");
  if (version != format.version) {
    throw InvalidInput(fmt::format("{}: format version {}; this build reads version {} of {} ({})", path,
                                   version, format.version, format.what, format.hint));
  }
  header.get<std::uint32_t>("reserved");
  const auto size = header.get<std::uint64_t>("payload size");
  const auto sum = header.get<std::uint64_t>("checksum");
  if (size != header.remaining()) {
    throw InvalidInput(
        fmt::format("{}: truncated or padded: the header says {} payload bytes, the file has {}", path, size,
                    header.remaining()));
  }
  bytes.erase(0, kHeaderBytes);
  if (fnv1a64(bytes.data(), bytes.size()) != sum) {
    throw InvalidInput(fmt::format("{}: checksum mismatch: the file is corrupted", path));
  }
  return bytes;
}

}  // namespace afford::binary
