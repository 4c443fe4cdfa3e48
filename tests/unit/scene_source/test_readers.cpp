// scene_source's readers on generated fixtures: every format read correctly, every broken file
// rejected with its name and the reason.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/scene_source/readers.hpp"
#include "test_support.hpp"

using namespace afford::scene_source;
namespace fs = std::filesystem;

namespace {

class Readers : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afford_readers_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string error_of(const std::function<void()>& f) { return afford::test::invalid_input_message(f); }

pcl::PointCloud<pcl::PointXYZRGBL> labelled_cloud() {
  pcl::PointCloud<pcl::PointXYZRGBL> c(4, 3);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c[i].x = 0.1f * i;
    c[i].y = -0.05f * i;
    c[i].z = 1.0f + 0.01f * i;
    c[i].r = 10;
    c[i].g = 20;
    c[i].b = 30;
    c[i].label = 20 + i;
  }
  c[5].x = c[5].y = c[5].z = 0.0f;  // a driver's "invalid" point
  return c;
}

void truncate_file(const std::string& p, double fraction) {
  const auto size = fs::file_size(p);
  fs::resize_file(p, static_cast<std::uintmax_t>(size * fraction));
}

}  // namespace

TEST_F(Readers, PcdBinaryCompressedKeepsLabelsAndMakesZeroPointsNan) {
  pcl::io::savePCDFile(path("a.pcd"), labelled_cloud(), true);
  const auto m = read_cloud_file(path("a.pcd"));
  EXPECT_EQ(m.width, 4u);
  EXPECT_EQ(m.height, 3u);
  ASSERT_NE(m.find_field("label"), nullptr);
  const auto c = afford::cloud::decode(m);
  EXPECT_FLOAT_EQ(c.points[7].z, 1.07f);
  EXPECT_TRUE(std::isnan(c.points[5].z));
  EXPECT_FALSE(c.points.is_dense);
  EXPECT_EQ(c.finite_count(), 11u);
  EXPECT_DOUBLE_EQ(c.find_extra("label")->values[11], 31.0);
  EXPECT_EQ(c.points[2].g, 20);
}

namespace {

// A PCLPointCloud2 with every PCD type our reader maps (I/U 1, 2, 4; F 4, 8), a COUNT of 5 and
// a 3-byte gap PCL writes as "_" padding: 7 x 3 points, no point at the origin.
pcl::PCLPointCloud2 every_type_cloud() {
  pcl::PCLPointCloud2 c;
  c.width = 7, c.height = 3;
  const auto field = [&](const char* name, std::uint32_t offset, std::uint8_t type, std::uint32_t count) {
    pcl::PCLPointField f;
    f.name = name, f.offset = offset, f.datatype = type, f.count = count;
    c.fields.push_back(f);
  };
  using F = pcl::PCLPointField;
  field("x", 0, F::FLOAT32, 1), field("y", 4, F::FLOAT32, 1), field("z", 8, F::FLOAT32, 1);
  field("hist", 12, F::FLOAT32, 5);  // 12..32
  field("i8", 32, F::INT8, 1);       // 33..35 left as a gap
  field("u16", 36, F::UINT16, 1), field("i16", 38, F::INT16, 1);
  field("u32", 40, F::UINT32, 1), field("i32", 44, F::INT32, 1);
  field("u8", 48, F::UINT8, 1);  // 49..55 a gap
  field("d", 56, F::FLOAT64, 1);
  c.point_step = 64, c.row_step = 64 * c.width;
  c.data.assign(std::size_t(c.row_step) * c.height, 0);
  for (std::uint32_t i = 0; i < c.width * c.height; ++i) {
    std::uint8_t* p = c.data.data() + i * c.point_step;
    const auto put = [&](std::uint32_t offset, auto v) { std::memcpy(p + offset, &v, sizeof v); };
    put(0, 0.125f * i - 1.0f), put(4, -0.0625f * i), put(8, 1.0f + 0.01f * i);
    for (int k = 0; k < 5; ++k) put(12 + 4 * k, 0.1f * k + 1e-3f * i);
    put(32, std::int8_t(-100 + 9 * i)), put(36, std::uint16_t(65000 + i)), put(38, std::int16_t(-32000 + i));
    put(40, std::uint32_t(4000000000u + i)), put(44, std::int32_t(-2000000000 + int(i))),
        put(48, std::uint8_t(250 + i % 6));
    put(56, 1e300 / (i + 1));
  }
  return c;
}

double value_of(const std::uint8_t* p, std::uint8_t datatype) {
  const auto get = [&](auto v) {
    std::memcpy(&v, p, sizeof v);
    return double(v);
  };
  switch (datatype) {
    case 1:
      return get(std::int8_t{});
    case 2:
      return get(std::uint8_t{});
    case 3:
      return get(std::int16_t{});
    case 4:
      return get(std::uint16_t{});
    case 5:
      return get(std::int32_t{});
    case 6:
      return get(std::uint32_t{});
    case 7:
      return get(float{});
    default:
      return get(double{});
  }
}

}  // namespace

// Our PCD reader against PCL's, on the files PCL's writer makes in each encoding: the same fields
// (types, counts), the same size and the same value in every point's every field. Ascii text is
// parsed by each reader from the same characters (8 significant digits): a float may differ by the
// last bit between parsing through double and directly, hence 1e-6 relative for floating point;
// integers are exact, and binary data is bytes.
TEST_F(Readers, PcdReaderAgreesWithPclsInEveryEncoding) {
  const pcl::PCLPointCloud2 written = every_type_cloud();
  pcl::PCDWriter writer;
  for (const char* encoding : {"ascii", "binary", "binary_compressed"}) {
    SCOPED_TRACE(encoding);
    const std::string file = path(std::string(encoding) + ".pcd");
    const std::string e = encoding;
    if (e == "ascii")
      writer.writeASCII(file, written, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), 8);
    else if (e == "binary")
      writer.writeBinary(file, written);
    else
      writer.writeBinaryCompressed(file, written);
    pcl::PCLPointCloud2 theirs;
    ASSERT_EQ(pcl::io::loadPCDFile(file, theirs), 0);
    const auto ours = read_cloud_file(file);
    EXPECT_EQ(ours.width, theirs.width);
    EXPECT_EQ(ours.height, theirs.height);
    EXPECT_TRUE(ours.is_dense);
    std::size_t compared = 0;
    for (const auto& f : theirs.fields) {
      if (f.name == "_") continue;
      const auto* g = ours.find_field(f.name);
      ASSERT_NE(g, nullptr) << f.name;
      EXPECT_EQ(g->datatype, f.datatype) << f.name;
      ASSERT_EQ(g->count, f.count) << f.name;
      const std::size_t size = afford::cloud::datatype_size(f.datatype);
      for (std::size_t i = 0; i < std::size_t(ours.width) * ours.height; ++i) {
        for (std::uint32_t k = 0; k < f.count; ++k) {
          const double a =
              value_of(ours.data.data() + i * ours.point_step + g->offset + k * size, g->datatype);
          const double b =
              value_of(theirs.data.data() + i * theirs.point_step + f.offset + k * size, f.datatype);
          if (f.datatype >= 7)
            EXPECT_NEAR(a, b, 1e-6 * std::abs(b)) << f.name << " point " << i;
          else
            EXPECT_EQ(a, b) << f.name << " point " << i;
          ++compared;
        }
      }
    }
    EXPECT_EQ(compared, 21u * 15u);  // 21 points x (3 + 5 + 7 values)
  }
  // The values written are the values read (binary: bytes).
  const auto ours = read_cloud_file(path("binary.pcd"));
  EXPECT_EQ(value_of(ours.data.data() + 20 * ours.point_step + ours.find_field("u32")->offset, 6),
            4000000020.0);
  EXPECT_EQ(value_of(ours.data.data() + 4 * ours.point_step + ours.find_field("i8")->offset, 1), -64.0);
}

// Regression of fuzz_pcd: on this binary PCD (a valid header, 240 bytes of points, then 7 bytes
// more), PCL 1.13's PCDReader asked for a 68 TB string and aborted the process. Ours reads the 12
// points the header announces.
TEST_F(Readers, FuzzFoundBinaryPcdReadsItsPointsWithoutPcl) {
  static const char kFound[] =
      "# .PCD v0.7 r -witten by afford_scene_srame_id camera_optical)\n"
      "VERSION 0.7\nFIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F F U\n"
      "COUNT 1 1 1 1 1\nWIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 12\nDATA binary\nFIELDSVERSION\377\000\000\200\077@\200\377\000\000\000\000\000\315\314\314"
      "=\000\000\000\000\256G\201\274\331v0.7\nVNT 7 1 1 1\nWINTS 3\n"
      "DATA asTA a\377\377\377\377\377\377\377\377\377\377\377\336\377\377\377\377\377\377\377\377\377\377"
      "\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377"
      "\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377\000\000\000\000\000"
      "\232\231\231>\315\314\314=\303\365\210\077G\200\377\000\001\000\000\000\000\000\000\000\315\314L>"
      "q=\212\077H\200\377\000\002\000\000\000\315\326\314=\315\314L>\037\205\213\077I\200\377\000\000\000"
      "\000\000\315\314L>\315\314L>\315\314\214\077J\200\377\000\001\000\000\000\232\231g\30126L>{\024\216"
      "\077K\200\377\000\002\000\000\000";
  std::ofstream(path("found.pcd"), std::ios::binary).write(kFound, sizeof kFound - 1);
  const auto m = read_cloud_file(path("found.pcd"));
  EXPECT_EQ(m.width, 4u);
  EXPECT_EQ(m.height, 3u);
  EXPECT_EQ(m.point_step, 20u);
  ASSERT_EQ(m.data.size(), 240u);
  EXPECT_EQ(std::memcmp(m.data.data(), kFound + 207, 240), 0);  // the bytes after "DATA binary\n"
}

TEST_F(Readers, PcdSizesThatCannotBeTrueAreRefusedBeforeAllocating) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  const auto refusal = [&](const std::string& name, const std::string& body) {
    std::ofstream(path(name), std::ios::binary) << body;
    return error_of([&] { read_cloud_file(path(name)); });
  };
  EXPECT_NE(refusal("wide.pcd", head + "WIDTH 4294967296\nHEIGHT 1\nDATA binary\n")
                .find("WIDTH 4294967296 exceeds"),
            std::string::npos);
  EXPECT_NE(refusal("huge.pcd", head + "WIDTH 65536\nHEIGHT 65536\nDATA binary\n" + std::string(64, 'a'))
                .find("truncated: binary data holds 64 bytes"),
            std::string::npos);
  std::string lzf = head + "WIDTH 100000\nHEIGHT 10\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {16, 12000000};  // 16 bytes claimed to hold 12 MB
  lzf.append(reinterpret_cast<const char*>(sizes), 8).append(16, '\0');
  EXPECT_NE(refusal("ratio.pcd", lzf).find("beyond LZF's largest ratio"), std::string::npos);
  std::string corrupt = head + "WIDTH 2\nHEIGHT 1\nDATA binary_compressed\n";
  const std::uint32_t small[2] = {8, 24};
  corrupt.append(reinterpret_cast<const char*>(small), 8).append(8, '\xff');  // not an LZF block
  EXPECT_NE(refusal("corrupt.pcd", corrupt).find("does not decompress to 24 bytes"), std::string::npos);
  EXPECT_NE(refusal("int64.pcd",
                    "VERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 8\nTYPE F F F U\nWIDTH 1\nDATA ascii\n1 2 3 4\n")
                .find("field 't' is U with SIZE 8: PointCloud2 has no 64-bit integer type"),
            std::string::npos);
  EXPECT_NE(
      refusal("twice.pcd", "VERSION 0.7\nFIELDS x y x\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n")
          .find("twice.pcd:2: field 'x' appears twice"),
      std::string::npos);
  EXPECT_NE(refusal("text.pcd", head + "WIDTH 2\nDATA ascii\n1 2 3\n1 two 3\n")
                .find("text.pcd:9: field 'y' value 'two' is not a 4-byte floating-point (TYPE F)"),
            std::string::npos);
  EXPECT_NE(
      refusal("range.pcd",
              "VERSION 0.7\nFIELDS x y z n\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nDATA ascii\n1 2 3 256\n")
          .find("field 'n' value '256' is not a 1-byte unsigned integer"),
      std::string::npos);
}

TEST_F(Readers, PcdAsciiAndPly) {
  pcl::io::savePCDFileASCII(path("b.pcd"), labelled_cloud());
  EXPECT_EQ(afford::cloud::decode(read_cloud_file(path("b.pcd"))).finite_count(), 11u);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (int i = 0; i < 10; ++i) xyz.push_back(pcl::PointXYZ(0.1f * i, 0.2f, 1.5f));
  pcl::io::savePLYFileBinary(path("c.ply"), xyz);
  const auto c = afford::cloud::decode(read_cloud_file(path("c.ply")));
  ASSERT_EQ(c.points.size(), 10u);
  EXPECT_FLOAT_EQ(c.points[9].x, 0.9f);
}

TEST_F(Readers, BrokenCloudFilesAreRejectedNamingTheFile) {
  EXPECT_NE(error_of([&] { read_cloud_file(path("missing.pcd")); }).find("missing.pcd: no such file"),
            std::string::npos);
  std::ofstream(path("empty.pcd")).close();
  EXPECT_NE(error_of([&] { read_cloud_file(path("empty.pcd")); }).find("empty.pcd: file is empty"),
            std::string::npos);
  std::ofstream(path("junk.pcd")) << "this is not a PCD file\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("junk.pcd")); }).find("junk.pcd"), std::string::npos);
  std::ofstream(path("cloud.xyz")) << "1 2 3\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("cloud.xyz")); }).find("unknown cloud file extension"),
            std::string::npos);
  for (const bool binary : {true, false}) {
    const std::string p = path(binary ? "truncated_bin.pcd" : "truncated_ascii.pcd");
    pcl::PointCloud<pcl::PointXYZRGBL> big(64, 48);
    for (auto& point : big) point.z = 1.0f;
    if (binary)
      pcl::io::savePCDFileBinary(p, big);
    else
      pcl::io::savePCDFileASCII(p, big);
    truncate_file(p, 0.5);
    EXPECT_NE(error_of([&] { read_cloud_file(p); }).find(p), std::string::npos) << p;
  }
  pcl::io::savePCDFile(path("truncated_compressed.pcd"), labelled_cloud(), true);
  truncate_file(path("truncated_compressed.pcd"), 0.8);
  EXPECT_NE(
      error_of([&] { read_cloud_file(path("truncated_compressed.pcd")); }).find("truncated_compressed.pcd"),
      std::string::npos);
}

TEST_F(Readers, DepthPngBackProjectsThroughIntrinsics) {
  cv::Mat depth(4, 6, CV_16UC1, cv::Scalar(0));
  depth.at<std::uint16_t>(1, 2) = 1500;  // 1.5 m in millimetres
  depth.at<std::uint16_t>(3, 5) = 800;
  cv::imwrite(path("d.png"), depth);
  Intrinsics k{500.0, 400.0, 2.5, 1.5};
  DepthEncoding e;
  e.scale = 0.001;
  const auto c = afford::cloud::decode(read_depth_image(path("d.png"), k, e));
  ASSERT_EQ(c.points.width, 6u);
  ASSERT_EQ(c.points.height, 4u);
  EXPECT_EQ(c.finite_count(), 2u);  // zero depth = no measurement
  const auto& p = c.points.at(2, 1);
  EXPECT_FLOAT_EQ(p.z, 1.5f);
  EXPECT_FLOAT_EQ(p.x, float((2 - 2.5) * 1.5 / 500.0));
  EXPECT_FLOAT_EQ(p.y, float((1 - 1.5) * 1.5 / 400.0));
  EXPECT_FLOAT_EQ(c.points.at(5, 3).x, float((5 - 2.5) * 0.8 / 500.0));
}

TEST_F(Readers, DepthTiffAndColourImage) {
  cv::Mat depth(2, 3, CV_16UC1, cv::Scalar(1000));
  cv::imwrite(path("d.tiff"), depth);
  cv::Mat color(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
  cv::imwrite(path("c.png"), color);
  const auto c =
      afford::cloud::decode(read_depth_image(path("d.tiff"), Intrinsics{}, DepthEncoding{}, path("c.png")));
  EXPECT_EQ(c.finite_count(), 6u);
  EXPECT_TRUE(c.has_color);
  EXPECT_EQ(c.points[0].r, 30);
  EXPECT_EQ(c.points[0].b, 10);
  cv::imwrite(path("small.png"), cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0)));
  EXPECT_NE(error_of([&] {
              read_depth_image(path("d.tiff"), Intrinsics{}, DepthEncoding{}, path("small.png"));
            }).find("colour image is 1x1"),
            std::string::npos);
}

TEST_F(Readers, NyuStyleKinectDisparityPgm) {
  cv::Mat raw(1, 3, CV_16UC1);
  raw.at<std::uint16_t>(0, 0) = 700;
  raw.at<std::uint16_t>(0, 1) = 1092;  // at the limit: invalid
  raw.at<std::uint16_t>(0, 2) = 2047;  // no measurement
  cv::imwrite(path("d.pgm"), raw);
  DepthEncoding e;
  e.kind = "kinect_disparity";
  const auto c = afford::cloud::decode(read_depth_image(path("d.pgm"), Intrinsics{}, e));
  EXPECT_EQ(c.finite_count(), 1u);
  EXPECT_NEAR(c.points[0].z, 351.3 / (1092.5 - 700.0), 1e-6);
  e.kind = "fahrenheit";
  EXPECT_NE(error_of([&] { read_depth_image(path("d.pgm"), Intrinsics{}, e); }).find("'fahrenheit'"),
            std::string::npos);
}

TEST_F(Readers, BrokenDepthImagesAreRejected) {
  cv::imwrite(path("rgb.png"), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_NE(error_of([&] {
              read_depth_image(path("rgb.png"), Intrinsics{}, DepthEncoding{});
            }).find("expected a 16-bit single-channel depth image"),
            std::string::npos);
  cv::imwrite(path("d.png"), cv::Mat(64, 64, CV_16UC1, cv::Scalar(1000)));
  truncate_file(path("d.png"), 0.3);
  const std::string e = error_of([&] { read_depth_image(path("d.png"), Intrinsics{}, DepthEncoding{}); });
  // OpenCV either refuses the truncated PNG or we do; in both cases the file is named.
  EXPECT_NE(e.find("d.png"), std::string::npos);
  Intrinsics bad;
  bad.fx = 0;
  EXPECT_NE(error_of([&] { read_depth_image(path("rgb.png"), bad, DepthEncoding{}); }).find("fx = 0"),
            std::string::npos);
}

TEST_F(Readers, GrabberIntrinsicsXml) {
  std::ofstream(path("k.xml"))
      << "<?xml version=\"1.0\"?>\n<rgb><focal_length_x>1</focal_length_x></rgb>\n"
         "<depth>\n<focal_length_x>525</focal_length_x>\n<focal_length_y>526</focal_length_y>\n"
         "<principal_point_x>320</principal_point_x>\n<principal_point_y>240.5</principal_point_y>\n"
         "<z_multiplication_factor>0.001</z_multiplication_factor>\n</depth>\n";
  const Intrinsics k = read_grabber_intrinsics(path("k.xml"));
  EXPECT_DOUBLE_EQ(k.fx, 525.0);
  EXPECT_DOUBLE_EQ(k.fy, 526.0);
  EXPECT_DOUBLE_EQ(k.cy, 240.5);
  EXPECT_DOUBLE_EQ(read_grabber_depth_scale(path("k.xml")), 0.001);
  std::ofstream(path("bad.xml")) << "<depth><focal_length_x>x</focal_length_x></depth>";
  EXPECT_NE(error_of([&] { read_grabber_intrinsics(path("bad.xml")); }).find("no numeric <focal_length_x>"),
            std::string::npos);
}

TEST_F(Readers, ImuTextFile) {
  std::ofstream(path("imu.txt")) << "[2018-4-13-Fri 21:29:53]\nEuler[0-2],Acc[0-2],Gyo[0-2],Mag[0-2]\n"
                                    "76.39,16.88,25.2,-950,64,202,21,-3,3,402,300,-91,\n";
  const Eigen::Vector3d a = read_imu_acceleration(path("imu.txt"));
  EXPECT_NEAR(a.x(), -950 * 9.80665e-3, 1e-12);
  EXPECT_NEAR(a.norm(), 9.54, 0.01);
  std::ofstream(path("bad.txt")) << "Euler[0-2],Acc[0-2]\n1,2,x,4,5,6\n";
  EXPECT_NE(error_of([&] { read_imu_acceleration(path("bad.txt")); }).find("bad.txt:2: 'x' is not a number"),
            std::string::npos);
  std::ofstream(path("short.txt")) << "Euler[0-2],Acc[0-2]\n1,2,3\n";
  EXPECT_NE(error_of([&] { read_imu_acceleration(path("short.txt")); }).find("expected at least 6 values"),
            std::string::npos);
}

TEST_F(Readers, KinectDisparityWithSwappedBytesIsDetected) {
  // What the NYU file does: little-endian samples in a (big-endian) PGM.
  cv::Mat raw(1, 2, CV_16UC1);
  const std::uint16_t value = 700, swapped = std::uint16_t((value >> 8) | (value << 8));
  raw.at<std::uint16_t>(0, 0) = swapped;
  raw.at<std::uint16_t>(0, 1) = std::uint16_t((2047 >> 8) | (2047 << 8));
  cv::imwrite(path("swapped.pgm"), raw);
  DepthEncoding e;
  e.kind = "kinect_disparity";
  auto c = afford::cloud::decode(read_depth_image(path("swapped.pgm"), Intrinsics{}, e));
  EXPECT_NEAR(c.points[0].z, 351.3 / (1092.5 - 700.0), 1e-6);
  EXPECT_EQ(c.finite_count(), 1u);
  e.swap_bytes = "false";
  c = afford::cloud::decode(read_depth_image(path("swapped.pgm"), Intrinsics{}, e));
  EXPECT_EQ(c.finite_count(), 0u);  // as read, both values are beyond the valid range
}

TEST_F(Readers, WrittenPcdReadsBackByteForByteWithTheCameraPose) {
  pcl::io::savePCDFileBinary(path("in.pcd"), labelled_cloud());
  const auto original = read_cloud_file(path("in.pcd"));
  const afford::geometry::Pose3 X_WC(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
      Eigen::Vector3d(0.5, -1.25, 1.5));
  write_pcd_file(original, X_WC, path("out.pcd"));
  const auto copy = read_cloud_file(path("out.pcd"));
  EXPECT_EQ(copy.width, original.width);
  EXPECT_EQ(copy.height, original.height);
  EXPECT_EQ(copy.point_step, original.point_step);
  EXPECT_EQ(copy.data, original.data);  // NaN points included: bytes, not values, are compared
  for (const auto& f : original.fields) {
    const auto* g = copy.find_field(f.name);
    ASSERT_NE(g, nullptr) << f.name;
    EXPECT_EQ(g->offset, f.offset) << f.name;
    EXPECT_EQ(g->datatype, f.datatype) << f.name;
    EXPECT_EQ(g->count, f.count) << f.name;
  }
  // VIEWPOINT carries X_WC; written with 9 significant digits.
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, type = 0;
  unsigned int offset = 0;
  ASSERT_EQ(pcl::PCDReader().readHeader(path("out.pcd"), header, origin, orientation, version, type, offset),
            0);
  EXPECT_LT((origin.head<3>().cast<double>() - X_WC.translation()).norm(), 1e-6);
  EXPECT_GT(std::abs(orientation.cast<double>().dot(X_WC.rotation())), 1.0 - 1e-6);
}

// Regressions of inputs fuzz_ply and fuzz_depth_image found (tests/fuzz): each crashed the
// process before the reader refused it.
TEST_F(Readers, FuzzFoundPlyAndImageHeadersAreRefusedNotCrashing) {
  // PCL's PLYReader asserted on a colour property without the others (the fuzzer's header, with
  // its garbage lines; and the same with only the colour rule broken).
  std::ofstream(path("blue_only.ply"), std::ios::binary)
      << "ply\nformat binary_little_endian 1.0\nelement vertex 2\nprogreen\nproperty uchar blue\n"
         "end_hproperty float z\nend_header\n"
      << std::string(16, '\0');
  EXPECT_NE(error_of([&] {
              read_cloud_file(path("blue_only.ply"));
            }).find("blue_only.ply:4: 'progreen' is not a PLY header line"),
            std::string::npos);
  std::ofstream(path("colours.ply"), std::ios::binary)
      << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar blue\nproperty uchar green\nproperty uchar red\nend_header\n0 0 1 1 2 3\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("colours.ply")); }).find("red, green, blue in that order"),
            std::string::npos);
  std::ofstream(path("no_z.ply"), std::ios::binary)
      << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("no_z.ply")); }).find("no x, y and z"), std::string::npos);
  // OpenCV's PGM decoder threw a cv::Exception (not InvalidInput) on this header.
  std::ofstream(path("bad.pgm"), std::ios::binary)
      << "P5\n85535\n# \x03/vsisparseP 6\n65535\n# \x03/vsisparseP5\n8 6\n6";
  EXPECT_NE(error_of([&] {
              read_depth_image(path("bad.pgm"), Intrinsics{}, DepthEncoding{});
            }).find("bad.pgm: cannot decode image"),
            std::string::npos);
}

// Regressions of fuzz_pcd (PCL's reader crashed on this header) and fuzz_stability_map (a header
// claiming more cells than the file holds was allocated first).
TEST_F(Readers, FuzzFoundPcdHeaderIsRefusedNotCrashing) {
  std::ofstream(path("run_on.pcd"), std::ios::binary)
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
         "WIDTH 3\rHEIGHT 1\nVIEWPOINT 0 0 0 1 \nDATA ascii\n1 2 3 0\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("run_on.pcd")); }).find("run_on.pcd:7: WIDTH has 3 values"),
            std::string::npos);
  std::ofstream(path("viewpoint.pcd"), std::ios::binary)
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 "
         "1\n"
         "POINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("viewpoint.pcd")); }).find("VIEWPOINT has 4 values"),
            std::string::npos);
}
