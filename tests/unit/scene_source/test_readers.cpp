// scene_source's readers on generated fixtures: every format read correctly, every broken file
// rejected with its name and the reason.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "afford/common/error.hpp"
#include "test_support.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/scene_source/readers.hpp"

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
    if (binary) pcl::io::savePCDFileBinary(p, big);
    else pcl::io::savePCDFileASCII(p, big);
    truncate_file(p, 0.5);
    EXPECT_NE(error_of([&] { read_cloud_file(p); }).find(p), std::string::npos) << p;
  }
  pcl::io::savePCDFile(path("truncated_compressed.pcd"), labelled_cloud(), true);
  truncate_file(path("truncated_compressed.pcd"), 0.8);
  EXPECT_NE(error_of([&] { read_cloud_file(path("truncated_compressed.pcd")); }).find("truncated_compressed.pcd"),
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
  const auto c = afford::cloud::decode(read_depth_image(path("d.tiff"), Intrinsics{}, DepthEncoding{}, path("c.png")));
  EXPECT_EQ(c.finite_count(), 6u);
  EXPECT_TRUE(c.has_color);
  EXPECT_EQ(c.points[0].r, 30);
  EXPECT_EQ(c.points[0].b, 10);
  cv::imwrite(path("small.png"), cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0)));
  EXPECT_NE(error_of([&] { read_depth_image(path("d.tiff"), Intrinsics{}, DepthEncoding{}, path("small.png")); })
                .find("colour image is 1x1"),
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
  EXPECT_NE(error_of([&] { read_depth_image(path("rgb.png"), Intrinsics{}, DepthEncoding{}); })
                .find("expected a 16-bit single-channel depth image"),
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
  std::ofstream(path("k.xml")) << "<?xml version=\"1.0\"?>\n<rgb><focal_length_x>1</focal_length_x></rgb>\n"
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
  const afford::geometry::Pose3 X_WC(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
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
  ASSERT_EQ(pcl::PCDReader().readHeader(path("out.pcd"), header, origin, orientation, version, type, offset), 0);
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
         "end_hproperty float z\nend_header\n" << std::string(16, '\0');
  EXPECT_NE(error_of([&] { read_cloud_file(path("blue_only.ply")); }).find("blue_only.ply:4: 'progreen' is not a PLY header line"),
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
  std::ofstream(path("bad.pgm"), std::ios::binary) << "P5\n85535\n# \x03/vsisparseP 6\n65535\n# \x03/vsisparseP5\n8 6\n6";
  EXPECT_NE(error_of([&] { read_depth_image(path("bad.pgm"), Intrinsics{}, DepthEncoding{}); }).find("bad.pgm: cannot decode image"),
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
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1\n"
         "POINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_NE(error_of([&] { read_cloud_file(path("viewpoint.pcd")); }).find("VIEWPOINT has 4 values"), std::string::npos);
}
