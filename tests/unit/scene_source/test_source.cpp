// FrameSource over files: directory listing, sequences, a bad file among good ones.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "afford/common/error.hpp"
#include "afford/scene_source/source.hpp"

using namespace afford::scene_source;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("afford_source_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

void write_pcd(const std::string& p, float z) {
  pcl::PointCloud<pcl::PointXYZ> c(3, 2);
  for (auto& point : c) point = pcl::PointXYZ(0.1f, 0.2f, z);
  pcl::io::savePCDFileBinary(p, c);
}
}  // namespace

TEST(FrameSourceFiles, DirectoryPrefersDepthImagesOverColourImages) {
  TempDir dir;
  cv::imwrite(dir / "0001_depth.png", cv::Mat(2, 2, CV_16UC1, cv::Scalar(900)));
  cv::imwrite(dir / "0000_depth.png", cv::Mat(2, 2, CV_16UC1, cv::Scalar(800)));
  cv::imwrite(dir / "0000_color.png", cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3)));
  const auto files = list_directory_frames(dir.path.string());
  ASSERT_EQ(files.size(), 2u);
  EXPECT_NE(files[0].find("0000_depth.png"), std::string::npos);
  EXPECT_NE(files[1].find("0001_depth.png"), std::string::npos);
}

TEST(FrameSourceFiles, DirectoryPrefersCloudsOverImages) {
  TempDir dir;
  write_pcd(dir / "b.pcd", 1.0f);
  write_pcd(dir / "a.pcd", 2.0f);
  cv::imwrite(dir / "depth.png", cv::Mat(2, 2, CV_16UC1, cv::Scalar(900)));
  const auto files = list_directory_frames(dir.path.string());
  ASSERT_EQ(files.size(), 2u);
  EXPECT_NE(files[0].find("a.pcd"), std::string::npos);
}

TEST(FrameSourceFiles, SequenceLoopsAndABadFileIsReportedWhileTheOthersGoOn) {
  TempDir dir;
  write_pcd(dir / "0.pcd", 1.0f);
  std::ofstream(dir / "1.pcd") << "VERSION .7\nFIELDS x y z\nbroken";
  write_pcd(dir / "2.pcd", 3.0f);
  SceneSourceParams params;
  params.inputs = {dir.path.string()};
  params.loop = false;
  FrameSource source(params);
  ASSERT_EQ(source.items().size(), 3u);
  EXPECT_FALSE(source.synthetic());
  EXPECT_EQ(source.frame(0).cloud.width, 3u);
  try {
    source.frame(1);
    FAIL() << "the broken file must be reported";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("1.pcd"), std::string::npos);
  }
  EXPECT_EQ(source.frame(2).cloud.height, 2u);
  EXPECT_TRUE(source.has_frame(2));
  EXPECT_FALSE(source.has_frame(3));
  params.loop = true;
  FrameSource looping(params);
  EXPECT_TRUE(looping.has_frame(100));
  EXPECT_EQ(looping.frame(3).origin, looping.frame(0).origin);
}

TEST(FrameSourceFiles, MissingAndUnsupportedInputsAreNamed) {
  TempDir dir;
  SceneSourceParams params;
  params.inputs = {dir / "nope.pcd"};
  try {
    FrameSource s(params);
    FAIL();
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("nope.pcd: no such file or directory"), std::string::npos);
  }
  std::ofstream(dir / "notes.txt") << "hello";
  params.inputs = {dir / "notes.txt"};
  EXPECT_THROW(FrameSource{params}, afford::InvalidInput);
  params.inputs = {dir.path.string()};  // a directory with nothing to publish
  EXPECT_THROW(FrameSource{params}, afford::InvalidInput);
}

// A depth image read with what was not given is said so when it is first read: the default
// intrinsics and depth scale are named, and depths no indoor camera sees (a PNG in mm x 8 read
// as mm puts a 1.2 m wall at 9.6 m) are called a likely scale error.
TEST(FrameSourceFiles, DepthImagesWarnOfDefaultsAndImplausibleDepths) {
  TempDir dir;
  cv::imwrite(dir / "mm.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(1200)));       // 1.2 m in mm
  cv::imwrite(dir / "mm8.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(1200 * 8)));  // 1.2 m in mm x 8
  SceneSourceParams params;
  params.inputs = {dir / "mm.png", dir / "mm8.png"};
  FrameSource source(params);
  const Frame mm = source.frame(0);
  EXPECT_NE(mm.warning.find("intrinsics are the defaults"), std::string::npos) << mm.warning;
  EXPECT_NE(mm.warning.find("depth scale is the default 0.001"), std::string::npos) << mm.warning;
  EXPECT_EQ(mm.warning.find("scale error"), std::string::npos) << mm.warning;
  const Frame mm8 = source.frame(1);
  EXPECT_NE(mm8.warning.find("median depth 9.60 m"), std::string::npos) << mm8.warning;
  EXPECT_TRUE(source.frame(2).warning.empty());  // said once per file
  // Given, nothing to say; the right scale for mm x 8 gives the 1.2 m.
  params.intrinsics.fx = params.intrinsics.fy = 519.0;
  params.depth.scale = 0.000125;
  FrameSource told(params);
  EXPECT_EQ(told.frame(1).warning, "");
}
