// The binary-file container of stability maps and fusion snapshots: what is written reads back
// field for field, and every way a file can be wrong is refused with the file and the field named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>

#include "afford/common/binary_file.hpp"
#include "afford/common/error.hpp"
#include "test_support.hpp"

namespace bf = afford::binary;
using afford::geometry::Pose3;

namespace {

constexpr bf::Format kTest{{'A', 'F', 'F', 'T', 'E', 'S', 'T', '\0'}, 3, "a test file", "write it again"};

std::string temp_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("afford_binary_" + name)).string();
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::string error_of(const std::function<void()>& f) { return afford::test::invalid_input_message(f); }

}  // namespace

TEST(BinaryFile, FieldsRoundTripAndTheHeaderIsTheDocumentedOne) {
  bf::Writer w;
  w.put<std::uint64_t>(42);
  w.put<double>(-0.125);
  w.put_string("left_hand");
  const Pose3 X(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                Eigen::Vector3d(0.1, -2.0, 3.5));
  w.put_pose(X);
  const std::string path = temp_file("round_trip.bin");
  bf::write_file(path, kTest, w.bytes());
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));

  // magic, version, reserved, payload size, then the payload after the 32-byte header.
  const std::string raw = file_bytes(path);
  ASSERT_EQ(raw.size(), bf::kHeaderBytes + w.bytes().size());
  EXPECT_EQ(raw.substr(0, 8), std::string("AFFTEST\0", 8));
  std::uint32_t version = 0;
  std::uint64_t size = 0;
  std::memcpy(&version, raw.data() + 8, 4);
  std::memcpy(&size, raw.data() + 16, 8);
  EXPECT_EQ(version, 3u);
  EXPECT_EQ(size, w.bytes().size());

  const std::string payload = bf::read_file(path, kTest);
  EXPECT_EQ(payload, w.bytes());
  bf::Reader r(payload, path);
  EXPECT_EQ(r.get<std::uint64_t>("id"), 42u);
  EXPECT_EQ(r.number("value"), -0.125);
  EXPECT_EQ(r.string("name"), "left_hand");
  EXPECT_TRUE(r.pose("pose").is_approx(X, 1e-15));
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_NO_THROW(r.expect_end("the pose"));
  std::filesystem::remove(path);
}

TEST(BinaryFile, WrongFilesAreRefusedNamingTheFileAndWhy) {
  bf::Writer w;
  for (int i = 0; i < 16; ++i) w.put<double>(i);
  const std::string path = temp_file("wrong.bin");
  bf::write_file(path, kTest, w.bytes());
  const std::string good = file_bytes(path);
  const auto load = [&] { bf::read_file(path, kTest); };

  std::string flipped = good;
  flipped[bf::kHeaderBytes + 40] ^= 0x10;
  write_bytes(path, flipped);
  EXPECT_NE(error_of(load).find("checksum mismatch"), std::string::npos) << error_of(load);
  write_bytes(path, good.substr(0, good.size() - 3));
  EXPECT_NE(error_of(load).find("truncated or padded"), std::string::npos) << error_of(load);
  write_bytes(path, good + "x");
  EXPECT_NE(error_of(load).find("truncated or padded"), std::string::npos) << error_of(load);
  write_bytes(path, good.substr(0, 20));  // inside the header
  EXPECT_NE(error_of(load).find("truncated"), std::string::npos) << error_of(load);
  std::string other = good;
  other[8] = 9;
  write_bytes(path, other);
  EXPECT_NE(error_of(load).find("version 9; this build reads version 3 of a test file (write it again)"),
            std::string::npos)
      << error_of(load);
  write_bytes(path, "{\"json\": true}");
  EXPECT_NE(error_of(load).find("not a test file (no AFFTEST\\x00 header)"), std::string::npos)
      << error_of(load);
  EXPECT_EQ(error_of(load).rfind(path, 0), 0u) << "every message starts with the file";
  std::filesystem::remove(path);
  EXPECT_NE(error_of(load).find("cannot open"), std::string::npos);
}

TEST(BinaryFile, TheReaderNamesTheFieldAndRefusesValuesNoWriterMakes) {
  bf::Writer w;
  w.put<std::uint32_t>(1000000);  // a count far beyond the bytes that follow
  w.put<double>(std::numeric_limits<double>::quiet_NaN());
  for (double v : {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0}) w.put(v);  // quaternion of norm 2
  w.put<std::uint32_t>(7);
  const std::string bytes = w.bytes();
  bf::Reader r(bytes, "f.bin");
  EXPECT_NE(error_of([&] {
              r.count("sample count", 8, 1u << 20);
            }).find("f.bin: sample count = 1000000 does not fit"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.number("certainty"); }).find("certainty is not finite"), std::string::npos);
  EXPECT_NE(error_of([&] { r.pose("mean"); }).find("mean rotation is not a unit quaternion (norm 2)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.get<std::uint64_t>("id"); }).find("truncated: id ends at byte"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.expect_end("the last field"); }).find("4 unexpected bytes after the last field"),
            std::string::npos);
}
