// The visualizer: colours from red to green by certainty, low certainties omitted, one LINE_LIST
// per label with a DELETEALL first, bimanual hands joined; and a PNG drawn over a cloud with the
// affordance's line where the camera sees it.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/visualizer/render.hpp"
#include "shapes.hpp"

namespace viz = afford::visualizer;
using Eigen::Vector3d;

TEST(Visualizer, MarkersOneLineListPerLabelColouredByCertainty) {
  std::vector<viz::DrawnAffordance> a = {
      {"Sp", afford::test::hand({0, 0, 0}, -Vector3d::UnitZ(), Vector3d::UnitX()), std::nullopt, 1.0},
      {"Sp", afford::test::hand({0.1, 0, 0}, -Vector3d::UnitZ(), Vector3d::UnitX()), std::nullopt, 0.0},
      {"Bi-Tn", afford::test::hand({0, 0.2, 1}, Vector3d::UnitY(), Vector3d::UnitZ()),
       afford::test::hand({0, -0.2, 1}, Vector3d::UnitY(), -Vector3d::UnitZ()), 0.5},
      {"G-Pr", afford::test::hand({0, 0, 0}, Vector3d::UnitY(), Vector3d::UnitZ()), std::nullopt, 0.01}};
  viz::RenderParams params;  // min_certainty 0.05: the G-Pr and the second Sp are omitted
  std_msgs::msg::Header header;
  header.frame_id("world");
  visualization_msgs::msg::MarkerArray out;
  viz::to_markers(a, params, header, out);
  namespace M = visualization_msgs::msg::Marker_Constants;
  ASSERT_EQ(out.markers().size(), 3u);  // DELETEALL, Sp, Bi-Tn
  EXPECT_EQ(out.markers()[0].action(), M::DELETEALL);
  std::map<std::string, const visualization_msgs::msg::Marker*> by_ns;
  for (const auto& m : out.markers()) by_ns[m.ns()] = &m;
  const auto& sp = *by_ns.at("Sp");
  EXPECT_EQ(sp.type(), M::LINE_LIST);
  EXPECT_EQ(sp.header().frame_id(), "world");
  ASSERT_EQ(sp.points().size(), 2u);                 // one pose: one segment
  EXPECT_EQ(sp.colors().size(), sp.points().size());
  EXPECT_FLOAT_EQ(sp.colors()[0].g(), 1.0f);         // certainty 1: green
  EXPECT_FLOAT_EQ(sp.colors()[0].r(), 0.0f);
  EXPECT_NEAR(sp.points()[0].z(), 0.04, 1e-12);      // from 4 cm out of the surface ...
  EXPECT_NEAR(sp.points()[1].z(), 0.0, 1e-12);       // ... to the contact
  const auto& tn = *by_ns.at("Bi-Tn");
  ASSERT_EQ(tn.points().size(), 6u);                 // two hands and the line joining them
  EXPECT_NEAR(tn.points()[4].y(), 0.2, 1e-12);
  EXPECT_NEAR(tn.points()[5].y(), -0.2, 1e-12);
  EXPECT_FLOAT_EQ(tn.colors()[0].r(), 0.5f);
  params.labels = {"Bi-Tn"};
  viz::to_markers(a, params, header, out);
  EXPECT_EQ(out.markers().size(), 2u);
}

TEST(Visualizer, PngDrawsThePoseWhereTheCameraSeesIt) {
  // A 64 x 48 organized cloud of a wall 1 m in front of the camera (fx = fy = 50, c = centre).
  afford::cloud::Cloud cloud;
  cloud.points.width = 64, cloud.points.height = 48;
  cloud.points.resize(64 * 48);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      auto& p = cloud.points[v * 64 + u];
      p.z = 1.0f, p.x = float((u - 31.5) / 50.0), p.y = float((v - 23.5) / 50.0);
    }
  }
  // A pose on the wall to the right of the centre, its grasp direction z sideways (+x), so its
  // 4 cm line runs from x = 0.16 to 0.20 m at 1 m; camera = world.
  const auto e = afford::test::hand({0.2, 0.0, 1.0}, Vector3d::UnitX(), Vector3d::UnitY());
  viz::RenderParams params;
  params.scale = 1.0;
  const std::string path = (std::filesystem::temp_directory_path() / "afford_test_visualizer.png").string();
  EXPECT_EQ(viz::render_png(cloud, afford::geometry::Pose3(), {{"Ln", e, std::nullopt, 1.0}}, params, path), 1u);
  const cv::Mat image = cv::imread(path);
  ASSERT_FALSE(image.empty());
  // u = 50 x + 31.5 over x in [0.16, 0.20]: pixels 39.5-41.5 (centres), row 23.5. Pixel (41, 24)
  // is on the line's middle and green; one far from it is not.
  const cv::Vec3b on = image.at<cv::Vec3b>(24, 41), off = image.at<cv::Vec3b>(10, 10);
  EXPECT_GT(on[1], 200);
  EXPECT_LT(on[2], 100);
  EXPECT_LT(off[1], 230);
  std::filesystem::remove(path);
  // A cloud that is not organized cannot be projected.
  afford::cloud::Cloud flat;
  flat.points.resize(10);
  flat.points.width = 10, flat.points.height = 1;
  EXPECT_THROW(viz::render_png(flat, afford::geometry::Pose3(), {}, params, path), afford::InvalidInput);
}
