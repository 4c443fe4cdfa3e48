// The visualizer: colours from red to green by certainty, low certainties omitted, one LINE_LIST
// per label with a DELETEALL first, bimanual hands joined; and a PNG drawn over a cloud with the
// affordance's line where the camera sees it; the plan picture with the robot where it stands
// (hidden behind a wall from the camera, not from above) and the target where it is; the
// affordance picture by label with the task's on top and the target ringed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/visualizer/markers.hpp"
#include "afford/visualizer/pictures.hpp"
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
  ASSERT_EQ(sp.points().size(), 2u);  // one pose: one segment
  EXPECT_EQ(sp.colors().size(), sp.points().size());
  EXPECT_FLOAT_EQ(sp.colors()[0].g(), 1.0f);  // certainty 1: green
  EXPECT_FLOAT_EQ(sp.colors()[0].r(), 0.0f);
  EXPECT_NEAR(sp.points()[0].z(), 0.04, 1e-12);  // from 4 cm out of the surface ...
  EXPECT_NEAR(sp.points()[1].z(), 0.0, 1e-12);   // ... to the contact
  const auto& tn = *by_ns.at("Bi-Tn");
  ASSERT_EQ(tn.points().size(), 6u);  // two hands and the line joining them
  EXPECT_NEAR(tn.points()[4].y(), 0.2, 1e-12);
  EXPECT_NEAR(tn.points()[5].y(), -0.2, 1e-12);
  EXPECT_FLOAT_EQ(tn.colors()[0].r(), 0.5f);
  params.labels = {"Bi-Tn"};
  viz::to_markers(a, params, header, out);
  EXPECT_EQ(out.markers().size(), 2u);
}

namespace {

// A 64 x 48 organized cloud of a wall 1 m in front of the camera (fx = fy = 50, c = centre).
afford::cloud::Cloud wall_cloud() {
  afford::cloud::Cloud cloud;
  cloud.points.width = 64, cloud.points.height = 48;
  cloud.points.resize(64 * 48);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      auto& p = cloud.points[v * 64 + u];
      p.z = 1.0f, p.x = float((u - 31.5) / 50.0), p.y = float((v - 23.5) / 50.0);
    }
  }
  return cloud;
}

}  // namespace

TEST(Visualizer, PngDrawsThePoseWhereTheCameraSeesIt) {
  const afford::cloud::Cloud cloud = wall_cloud();
  // A pose on the wall to the right of the centre, its grasp direction z sideways (+x), so its
  // 4 cm line runs from x = 0.16 to 0.20 m at 1 m; camera = world.
  const auto e = afford::test::hand({0.2, 0.0, 1.0}, Vector3d::UnitX(), Vector3d::UnitY());
  viz::RenderParams params;
  params.scale = 1.0;
  const std::string path = (std::filesystem::temp_directory_path() / "afford_test_visualizer.png").string();
  EXPECT_EQ(viz::render_png(cloud, afford::geometry::Pose3(), {{"Ln", e, std::nullopt, 1.0}}, params, path),
            1u);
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

// One panel per label, side by side under a caption, each with its own label's poses only; a
// spacing keeps the most certain pose of each cube.
TEST(Visualizer, PanelsShowOneLabelEachAndSpacingThinsThePoses) {
  const afford::cloud::Cloud cloud = wall_cloud();
  // Sideways 4 cm lines on the wall: two Ln 1 cm apart right of the centre (u 39.5-41.5, rows
  // 23.5 and 24), one Sp to the left (x = -0.2: u 21.5-23.5).
  const auto at = [](double x, double y) {
    return afford::test::hand({x, y, 1.0}, Vector3d::UnitX(), Vector3d::UnitY());
  };
  const std::vector<viz::DrawnAffordance> a = {{"Ln", at(0.2, 0.0), std::nullopt, 0.9},
                                               {"Ln", at(0.2, 0.01), std::nullopt, 0.8},
                                               {"Sp", at(-0.16, 0.0), std::nullopt, 1.0}};
  viz::RenderParams params;
  params.scale = 1.0;
  params.panels = true;
  params.labels = {"Ln", "Sp", "Bi-Tn"};
  const std::string path = (std::filesystem::temp_directory_path() / "afford_test_panels.png").string();
  EXPECT_EQ(viz::render_png(cloud, afford::geometry::Pose3(), a, params, path), 3u);
  cv::Mat image = cv::imread(path);
  ASSERT_FALSE(image.empty());
  ASSERT_EQ(image.cols, 3 * 64);  // one panel per label asked for, an empty one too
  const int title = image.rows - 48;
  ASSERT_GT(title, 0);
  const auto green = [&](int panel, int u, int v) {
    const cv::Vec3b p = image.at<cv::Vec3b>(title + v, panel * 64 + u);
    return p[1] > 200 && p[2] < 100;
  };
  EXPECT_TRUE(green(0, 41, 24));   // Ln in the first panel ...
  EXPECT_FALSE(green(0, 22, 24));  // ... and not Sp
  EXPECT_TRUE(green(1, 22, 24));   // Sp in the second ...
  EXPECT_FALSE(green(1, 41, 24));  // ... and not Ln
  for (int u = 0; u < 64; ++u) {
    for (int v = 0; v < 48; ++v) EXPECT_FALSE(green(2, u, v)) << u << " " << v;  // no Bi-Tn
  }
  // Cropped at 4 PNG pixels per cloud pixel (256 x 192 a panel): the lines span u = 86-166 and v
  // = 94-98, so with the 40 px margin each panel shows about 160 x 120 of the view (a few pixels
  // more for where the line ends round to), lines included.
  params.scale = 4.0;
  params.crop = true;
  viz::render_png(cloud, afford::geometry::Pose3(), a, params, path);
  image = cv::imread(path);
  ASSERT_FALSE(image.empty());
  ASSERT_EQ(image.cols % 3, 0);
  const int shown = image.cols / 3;
  EXPECT_GE(shown, 160);
  EXPECT_LE(shown, 166);
  EXPECT_NEAR(image.rows - title, shown * 0.75, 1.0);  // the view's aspect ratio
  std::size_t green_pixels = 0;
  for (int y = title; y < image.rows; ++y) {
    for (int x = 0; x < shown; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      green_pixels += p[1] > 200 && p[2] < 100;
    }
  }
  EXPECT_GT(green_pixels, 20u);  // the Ln lines, 8 px long and 3 px thick each
  params.scale = 1.0;
  params.crop = false;
  // 5 cm cubes: the two Ln share one, the more certain (0.9) is drawn.
  params.spacing = 0.05;
  params.panels = false;
  EXPECT_EQ(viz::render_png(cloud, afford::geometry::Pose3(), a, params, path), 2u);
  image = cv::imread(path);
  EXPECT_EQ(image.cols, 64);
  EXPECT_EQ(image.rows, 48);
  std::filesystem::remove(path);
}

namespace {

// A room seen by a camera 1.5 m above the floor looking along world +x: the floor (z = 0) and a
// wall at x = 3 m. 160 x 120 pixels, fx = fy = 100, principal point at the centre. Camera axes:
// z = world x, x = world -y, y = world -z.
struct Room {
  afford::cloud::Cloud cloud;
  afford::geometry::Pose3 X_WC;
  static constexpr double kF = 100.0, kCx = 79.5, kCy = 59.5, kHeight = 1.5, kWall = 3.0;
  Room() {
    Eigen::Matrix3d R;
    R.col(0) = -Vector3d::UnitY(), R.col(1) = -Vector3d::UnitZ(), R.col(2) = Vector3d::UnitX();
    X_WC = afford::geometry::Pose3(R, Vector3d(0, 0, kHeight));
    cloud.points.width = 160, cloud.points.height = 120;
    cloud.points.resize(160 * 120);
    for (int v = 0; v < 120; ++v) {
      for (int u = 0; u < 160; ++u) {
        const Vector3d ray((u - kCx) / kF, (v - kCy) / kF, 1.0);  // camera frame, z = 1
        const Vector3d ray_W = R * ray;
        double t = (kWall - 0.0) / ray_W.x();                      // the wall
        if (ray_W.z() < 0) t = std::min(t, -kHeight / ray_W.z());  // the floor, when nearer
        const Vector3d p = t * ray;
        auto& q = cloud.points[std::size_t(v) * 160 + u];
        q.x = float(p.x()), q.y = float(p.y()), q.z = float(p.z());
      }
    }
  }
  // Where the plan picture draws a world point of the camera view (PNG pixel).
  cv::Point pixel(const viz::PictureLayout& l, const Vector3d& p_W) const {
    const Vector3d p = X_WC.inverse() * p_W;
    const double u = l.intrinsics.fx * p.x() / p.z() + l.intrinsics.cx,
                 v = l.intrinsics.fy * p.y() / p.z() + l.intrinsics.cy;
    return cv::Point(l.camera_x + int(std::lround((u + 0.5) * l.camera_scale - 0.5)),
                     l.camera_y + int(std::lround((v + 0.5) * l.camera_scale - 0.5)));
  }
  // ... and of the overhead view.
  static cv::Point overhead_pixel(const viz::PictureLayout& l, const Vector3d& p_W) {
    const double m = l.overhead_metres_per_pixel;
    return cv::Point(
        l.overhead_x +
            int(std::lround(0.5 * l.overhead_width + (p_W.x() - l.overhead_centre_W.x()) / m - 0.5)),
        l.overhead_y +
            int(std::lround(0.5 * l.overhead_height - (p_W.y() - l.overhead_centre_W.y()) / m - 0.5)));
  }
};

// The robot's violet, at any shade: blue and red well above green (the grey scene has all three
// equal; the paths' blue and orange, the targets' green and yellow fail one of the two).
bool robot_pixel(const cv::Vec3b& bgr) { return bgr[0] > bgr[1] + 20 && bgr[2] > bgr[1] + 8; }

std::size_t robot_pixels(const cv::Mat& image, const cv::Rect& region) {
  std::size_t n = 0;
  for (int y = region.y; y < region.y + region.height; ++y) {
    for (int x = region.x; x < region.x + region.width; ++x) n += robot_pixel(image.at<cv::Vec3b>(y, x));
  }
  return n;
}

// The robot standing on the floor with its root above (x, y), facing the camera.
viz::DrawnRobot standing_robot(double x, double y) {
  viz::DrawnRobot robot;
  robot.model = afford::robot::RobotModel::from_urdf_file(std::string(AFFORD_SOURCE_DIR) +
                                                          "/robots/afford_humanoid.urdf");
  robot.configuration = Eigen::VectorXd::Zero(Eigen::Index(robot.model->num_joints()));
  afford::robot::LinkPoses X_RL;
  robot.model->forward_kinematics(robot.configuration, X_RL);
  const double lowest = robot.model->lowest_point(X_RL, {});
  robot.X_WR = Eigen::Translation3d(x, y, -lowest) * Eigen::AngleAxisd(M_PI, Vector3d::UnitZ());
  robot.ghosts.push_back(robot.configuration);
  return robot;
}

}  // namespace

TEST(Visualizer, PlanPictureShowsTheRobotWhereItStandsAndTheTargetWhereItIs) {
  const Room room;
  viz::PlanPicture picture;
  picture.title = "test room | task G-Pr | SUCCESS";
  picture.robot = standing_robot(2.0, 0.0);
  // A grasp 1 m in front of the camera, to the robot's side and in the open: nothing hides it.
  const Vector3d grasp(1.2, 0.5, 1.0);
  picture.targets.push_back(
      {"left grasp", afford::test::hand(grasp, Vector3d::UnitX(), Vector3d::UnitZ()), 0x00B400, false});
  viz::DrawnPath path;
  path.points = {grasp + Vector3d(0.3, 0, -0.3), grasp};
  picture.paths.push_back(path);
  picture.path_names.push_back("left hand's path");
  const std::string file = (std::filesystem::temp_directory_path() / "afford_test_plan_picture.png").string();
  const viz::PictureLayout layout = viz::render_plan_png(room.cloud, room.X_WC, picture, file);
  const cv::Mat image = cv::imread(file);
  ASSERT_FALSE(image.empty());
  std::filesystem::remove(file);
  // Two panels side by side under the title: the camera's (scaled to 640 wide) and the overhead.
  EXPECT_EQ(layout.camera_scale, 4.0);
  EXPECT_EQ(layout.overhead_x, 640 + 4);
  EXPECT_NEAR(layout.intrinsics.fx, Room::kF, 1e-3);  // fitted to float coordinates
  const cv::Rect camera(layout.camera_x, layout.camera_y, 640, 480);
  const cv::Rect overhead(layout.overhead_x, layout.overhead_y, layout.overhead_width,
                          layout.overhead_height);
  ASSERT_LE(overhead.x + overhead.width, image.cols);
  ASSERT_LE(camera.y + camera.height, image.rows);
  // The robot, 2 m in front of a camera with a 77 degree field of view, is seen: its pelvis
  // (0.28 m wide, 0.12 m tall at 2 m: 56 x 24 PNG pixels) alone covers over 1000 pixels. The
  // picture's own pixels count, not the renderer's report (which must agree with them).
  const std::size_t seen_camera = robot_pixels(image, camera), seen_overhead = robot_pixels(image, overhead);
  EXPECT_GT(seen_camera, 1000u);
  EXPECT_GT(seen_overhead, 100u);
  EXPECT_GT(layout.robot_pixels_camera, 1000u);
  // The pelvis' centre, where the camera view puts it and where the overhead view does.
  const Vector3d pelvis = picture.robot->X_WR.translation();
  const cv::Point at_pelvis = room.pixel(layout, pelvis);
  EXPECT_TRUE(robot_pixel(image.at<cv::Vec3b>(at_pelvis))) << "camera view at " << at_pelvis;
  const cv::Point above_pelvis = Room::overhead_pixel(layout, pelvis);
  EXPECT_TRUE(robot_pixel(image.at<cv::Vec3b>(above_pelvis))) << "overhead view at " << above_pelvis;
  // The grasp: a green disc where the camera sees the grasp point, and where it is from above.
  for (const cv::Point p : {room.pixel(layout, grasp), Room::overhead_pixel(layout, grasp)}) {
    const cv::Vec3b c = image.at<cv::Vec3b>(p);
    EXPECT_GT(c[1], 150) << "at " << p;
    EXPECT_LT(c[0], 60) << "at " << p;
    EXPECT_LT(c[2], 60) << "at " << p;
  }
}

TEST(Visualizer, PlanPictureHidesTheRobotBehindTheWall) {
  const Room room;
  viz::PlanPicture picture;
  picture.robot = standing_robot(Room::kWall + 1.0, 0.0);  // 1 m behind the wall
  const std::string file = (std::filesystem::temp_directory_path() / "afford_test_plan_hidden.png").string();
  const viz::PictureLayout layout = viz::render_plan_png(room.cloud, room.X_WC, picture, file);
  const cv::Mat image = cv::imread(file);
  ASSERT_FALSE(image.empty());
  std::filesystem::remove(file);
  const cv::Rect camera(layout.camera_x, layout.camera_y, 640, 480);
  const cv::Rect overhead(layout.overhead_x, layout.overhead_y, layout.overhead_width,
                          layout.overhead_height);
  EXPECT_EQ(layout.robot_pixels_camera, 0u);
  EXPECT_EQ(robot_pixels(image, camera), 0u);
  EXPECT_GT(robot_pixels(image, overhead), 100u);  // from above nothing hides it
}

TEST(Visualizer, AffordancePictureColoursByLabelTheTasksOnTopAndRingsTheTarget) {
  const Room room;
  // Two affordances on the same spot of the wall, both lines sideways: the task's label (Ln,
  // less certain) must be drawn over the other (Sp), in its own colour.
  const Vector3d spot(Room::kWall, 0.3, 1.5);
  const auto along = afford::test::hand(spot, Vector3d::UnitY(), Vector3d::UnitZ());
  std::vector<viz::DrawnAffordance> a = {{"Ln", along, std::nullopt, 0.6}, {"Sp", along, std::nullopt, 1.0}};
  viz::AffordancePicture picture;
  picture.title = "test room";
  picture.top_label = "Ln";
  picture.scale = 4.0;
  picture.line_length = 0.1;
  picture.ringed.push_back(afford::geometry::Pose3(Eigen::Quaterniond::Identity(), spot));
  const std::string file =
      (std::filesystem::temp_directory_path() / "afford_test_affordance_picture.png").string();
  const viz::PictureLayout layout = viz::render_affordances_png(room.cloud, room.X_WC, a, picture, file);
  const cv::Mat image = cv::imread(file);
  ASSERT_FALSE(image.empty());
  std::filesystem::remove(file);
  // The line runs 10 cm along -y from the spot, i.e. rightwards in the image (camera x = -y):
  // its middle is 5 cm from the spot, 1.7 PNG pixels per cm at 3 m with scale 4.
  const cv::Point middle = room.pixel(layout, spot - Vector3d(0, 0.05, 0));
  const cv::Vec3b drawn = image.at<cv::Vec3b>(middle);
  const std::uint32_t ln = viz::label_colour("Ln"), sp = viz::label_colour("Sp");
  ASSERT_NE(ln, sp);
  // Ln at certainty 0.6 is drawn at brightness 0.35 + 0.65 * 0.6 = 0.74 of its colour.
  const double brightness = 0.35 + 0.65 * 0.6;
  EXPECT_NEAR(drawn[2], brightness * ((ln >> 16) & 0xFF), 25) << "red at " << middle;
  EXPECT_NEAR(drawn[1], brightness * ((ln >> 8) & 0xFF), 25) << "green at " << middle;
  EXPECT_NEAR(drawn[0], brightness * (ln & 0xFF), 25) << "blue at " << middle;
  // The ring: dark pixels 12 * sqrt(4) = 24 px from the target, in every direction.
  const cv::Point centre = room.pixel(layout, spot);
  for (const cv::Point d : {cv::Point(0, -24), cv::Point(0, 24), cv::Point(-24, 0)}) {
    const cv::Vec3b c = image.at<cv::Vec3b>(centre + d);
    EXPECT_LT(int(c[0]) + c[1] + c[2], 300) << "ring at " << centre + d;
  }
  // Distinct colours for the hierarchy's labels.
  std::set<std::uint32_t> colours;
  for (const char* label :
       {"Sp", "Ln", "G", "G-Pl", "G-Pr", "Hd", "Lf", "Ps", "Tn", "Bi-Sp", "Bi-G-Pr", "Bi-Hd", "Bi-Tn"}) {
    colours.insert(viz::label_colour(label));
  }
  EXPECT_EQ(colours.size(), 13u);
}
