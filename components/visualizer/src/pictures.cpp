#include "afford/visualizer/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "afford/common/error.hpp"
#include "afford/common/hash.hpp"
#include "afford/common/point_cloud.hpp"
#include "canvas.hpp"

namespace afford::visualizer {
namespace {

using detail::LegendEntry;
using Eigen::Vector3d;

constexpr int kTitleHeight = 34;
constexpr int kGap = 4;               // between the two panels
constexpr double kTargetLine = 0.08;  // a target's approach line [m]
constexpr double kGhostAlpha = 0.2;   // the robot along the trajectory
// The robot where the plan ends: opaque from above; in the camera's view, often standing between
// the camera and what it reaches for, translucent enough to show it.
constexpr double kCameraRobotAlpha = 0.6;
constexpr int kMinCameraWidth = 640;  // small clouds are scaled up to this width

// A target: its approach line, a disc or ring at the contact, its text beside it.
template <class View>
void draw_target(View& view, const DrawnTarget& t, bool with_text) {
  const cv::Scalar colour = detail::bgr(t.color);
  cv::Point contact, back;
  if (!view.project(t.pose.translation(), contact)) return;
  if (view.project(pose_line(t.pose, kTargetLine).first, back)) {
    cv::line(view.panel().image, back, contact, colour, 3, cv::LINE_AA);
  }
  if (t.ring) {
    cv::circle(view.panel().image, contact, 10, cv::Scalar(30, 30, 30), 4, cv::LINE_AA);
    cv::circle(view.panel().image, contact, 10, colour, 2, cv::LINE_AA);
  } else {
    cv::circle(view.panel().image, contact, 9, cv::Scalar(30, 30, 30), cv::FILLED, cv::LINE_AA);
    cv::circle(view.panel().image, contact, 7, colour, cv::FILLED, cv::LINE_AA);
  }
  if (with_text && !t.ring)
    detail::put_text(view.panel().image, t.text, contact + cv::Point(13, -8), 0.5, cv::Scalar(30, 30, 30));
}

template <class View>
void draw_path(View& view, const DrawnPath& path) {
  const cv::Scalar colour = detail::bgr(path.color);
  cv::Point previous;
  bool have_previous = false;
  for (const auto& p : path.points) {
    cv::Point q;
    const bool visible = view.project(p, q);
    if (visible && have_previous) cv::line(view.panel().image, previous, q, colour, 3, cv::LINE_AA);
    previous = q;
    have_previous = visible;
  }
  cv::Point start;
  if (!path.points.empty() && view.project(path.points.front(), start)) {
    cv::circle(view.panel().image, start, 4, colour, cv::FILLED, cv::LINE_AA);
  }
}

// Ghosts first (faded, hiding nothing), then the solid robot; returns the solid robot's pixels.
template <class View>
std::size_t draw_robot(View& view, const DrawnRobot& robot, const Vector3d& light_W, double alpha) {
  if (!robot.model) return 0;
  const cv::Scalar colour = detail::bgr(kRobotColour);
  for (const auto& q : robot.ghosts) {
    detail::draw_robot(view, detail::robot_triangles(*robot.model, robot.X_WR, q), light_W, colour,
                       kGhostAlpha, false);
  }
  return detail::draw_robot(view, detail::robot_triangles(*robot.model, robot.X_WR, robot.configuration),
                            light_W, colour, alpha, true);
}

// A 1 m bar in the overhead view's corner, and the axes' directions.
void draw_scale(detail::OverheadView& view) {
  cv::Mat& image = view.panel().image;
  const int length = int(std::lround(1.0 / view.metres_per_pixel()));
  const cv::Point a(12, image.rows - 16), b(12 + std::min(length, image.cols - 24), image.rows - 16);
  cv::line(image, a, b, cv::Scalar(40, 40, 40), 2);
  detail::put_text(image, length <= image.cols - 24 ? "1 m" : "> 1 m", a + cv::Point(0, -8), 0.45,
                   cv::Scalar(40, 40, 40));
}

std::vector<Vector3d> overhead_extent(const PlanPicture& picture) {
  std::vector<Vector3d> extra;
  if (picture.robot) {
    extra.push_back(picture.robot->X_WR.translation() + Vector3d(0.4, 0.4, 0));
    extra.push_back(picture.robot->X_WR.translation() - Vector3d(0.4, 0.4, 0));
  }
  for (const auto& t : picture.targets) extra.push_back(t.pose.translation());
  return extra;
}

}  // namespace

std::uint32_t label_colour(const std::string& label) {
  // The hierarchy's 22 labels (hierarchy.yaml), each its own colour: Kelly's colours of maximum
  // contrast without white and the two violets (the robot's), and three more.
  static const std::vector<std::string> known = {
      "G-Pl",  "G-Pr",    "G",          "Sp",         "Ln",         "Hd",        "Lf",    "Ps",
      "Tn",    "Bi-G-Pl", "Bi-G-Pr",    "Bi-G",       "Bi-Sp",      "Bi-Ln",     "Bi-Hd", "Bi-Lf",
      "Bi-Ps", "Bi-Tn",   "Bi-G-Al-Pl", "Bi-G-Al-Pr", "Bi-G-Op-Pl", "Bi-G-Op-Pr"};
  static const std::uint32_t palette[] = {0xF3C300, 0xBE0032, 0x0067A5, 0x008856, 0xF38400, 0xE68FAC,
                                          0x882D17, 0x8DB600, 0x00CED1, 0xC2B280, 0xE25822, 0x848482,
                                          0xA1CAF1, 0xF6A600, 0xB3446C, 0x654522, 0xDCD300, 0xFF1493,
                                          0x2B3D26, 0xF99379, 0x222222, 0x000080};
  static_assert(sizeof(palette) / sizeof(palette[0]) == 22, "one colour per label");
  const auto it = std::find(known.begin(), known.end(), label);
  if (it != known.end()) return palette[std::size_t(it - known.begin())];
  return palette[afford::fnv1a64(label.data(), label.size()) % 22];
}

PictureLayout render_plan_png(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                              const PlanPicture& picture, const std::string& path) {
  const double s = std::max(1.0, double(kMinCameraWidth) / cloud_C.points.width);
  const int cam_w = int(std::lround(cloud_C.points.width * s)),
            cam_h = int(std::lround(cloud_C.points.height * s));
  const int over = cam_h;
  std::vector<LegendEntry> legend;
  if (picture.robot) {
    legend.push_back({"robot at its stance, where the plan ends (faded: along the way)",
                      detail::bgr(kRobotColour), LegendEntry::Mark::Box});
  }
  for (std::size_t i = 0; i < picture.paths.size(); ++i) {
    legend.push_back({i < picture.path_names.size() ? picture.path_names[i] : "path",
                      detail::bgr(picture.paths[i].color), LegendEntry::Mark::Line});
  }
  for (const auto& t : picture.targets) {
    legend.push_back(
        {t.text, detail::bgr(t.color), t.ring ? LegendEntry::Mark::Ring : LegendEntry::Mark::Disc});
  }
  const int width = cam_w + kGap + over;
  const int legend_h = detail::legend_height(legend, width);
  cv::Mat image(kTitleHeight + cam_h + legend_h, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat key(image.size(), CV_32F);
  const cv::Rect cam_rect(0, kTitleHeight, cam_w, cam_h), over_rect(cam_w + kGap, kTitleHeight, over, over);

  PictureLayout layout;
  layout.title_height = kTitleHeight;
  layout.camera_x = cam_rect.x, layout.camera_y = cam_rect.y, layout.camera_scale = s;
  layout.overhead_x = over_rect.x, layout.overhead_y = over_rect.y;
  layout.overhead_width = over_rect.width, layout.overhead_height = over_rect.height;

  detail::CameraView camera(cloud_C, X_WC, s, {image(cam_rect), key(cam_rect)});
  layout.intrinsics = camera.intrinsics();
  if (picture.robot)
    layout.robot_pixels_camera = draw_robot(camera, *picture.robot, camera.forward_W(), kCameraRobotAlpha);
  for (const auto& p : picture.paths) draw_path(camera, p);
  for (const auto& t : picture.targets) draw_target(camera, t, true);
  detail::put_text(camera.panel().image, "camera view", cv::Point(8, 20), 0.5, cv::Scalar(40, 40, 40));

  detail::OverheadView overhead(cloud_C, X_WC, overhead_extent(picture), {image(over_rect), key(over_rect)});
  layout.overhead_metres_per_pixel = overhead.metres_per_pixel();
  layout.overhead_centre_W = overhead.centre();
  if (picture.robot) {
    layout.robot_pixels_overhead =
        draw_robot(overhead, *picture.robot, Vector3d(0.3, 0.2, 1.0).normalized(), 1.0);
  }
  for (const auto& p : picture.paths) draw_path(overhead, p);
  for (const auto& t : picture.targets) draw_target(overhead, t, false);
  draw_scale(overhead);
  detail::put_text(overhead.panel().image, "from above (x right, y up)", cv::Point(8, 20), 0.5,
                   cv::Scalar(40, 40, 40));

  detail::draw_title(image, picture.title, kTitleHeight);
  detail::draw_legend(image, legend, legend_h);
  detail::write_png(image, path);
  return layout;
}

PictureLayout render_affordances_png(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                                     const std::vector<DrawnAffordance>& affordances,
                                     const AffordancePicture& picture, const std::string& path) {
  const double s = std::max(picture.scale, 1.0);
  const int cam_w = int(std::lround(cloud_C.points.width * s)),
            cam_h = int(std::lround(cloud_C.points.height * s));
  // The labels drawn, the requested one last (on top), each least certain first.
  std::vector<std::size_t> order;
  std::map<std::string, std::size_t> count;
  for (std::size_t i = 0; i < affordances.size(); ++i) {
    if (!(affordances[i].certainty >= picture.min_certainty)) continue;
    order.push_back(i);
    ++count[affordances[i].label];
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool top_a = affordances[a].label == picture.top_label,
               top_b = affordances[b].label == picture.top_label;
    if (top_a != top_b) return top_b;
    return affordances[a].certainty < affordances[b].certainty;
  });
  std::vector<std::pair<std::string, std::size_t>> by_count(count.begin(), count.end());
  std::stable_sort(by_count.begin(), by_count.end(), [&](const auto& a, const auto& b) {
    if ((a.first == picture.top_label) != (b.first == picture.top_label)) return a.first == picture.top_label;
    return a.second > b.second;
  });
  std::vector<LegendEntry> legend;
  for (const auto& [label, n] : by_count) {
    legend.push_back({label + " (" + std::to_string(n) + (label == picture.top_label ? ", the task's)" : ")"),
                      detail::bgr(label_colour(label)), LegendEntry::Mark::Line});
  }
  if (!picture.ringed.empty())
    legend.push_back({"chosen target", cv::Scalar(30, 30, 30), LegendEntry::Mark::Ring});
  legend.push_back({"brighter = more certain", cv::Scalar(200, 200, 200), LegendEntry::Mark::Box});
  const int legend_h = detail::legend_height(legend, cam_w);
  cv::Mat image(kTitleHeight + cam_h + legend_h, cam_w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat key(image.size(), CV_32F);
  const cv::Rect cam_rect(0, kTitleHeight, cam_w, cam_h);
  detail::CameraView camera(cloud_C, X_WC, s, {image(cam_rect), key(cam_rect)});

  const int thickness = std::max(1, int(std::lround(s * 0.75)));
  for (const std::size_t i : order) {
    const DrawnAffordance& a = affordances[i];
    const double brightness = 0.35 + 0.65 * std::clamp(a.certainty, 0.0, 1.0);
    const cv::Scalar colour = detail::bgr(label_colour(a.label)) * brightness;
    const bool top = a.label == picture.top_label;  // the task's label: thicker, edged in black
    cv::Point p0, p1;
    for (const auto* e : {&a.e1, a.e2 ? &*a.e2 : nullptr}) {
      if (e == nullptr) continue;
      const auto [from, to] = pose_line(*e, picture.line_length);
      if (camera.project(from, p0) && camera.project(to, p1)) {
        if (top) cv::line(camera.panel().image, p0, p1, cv::Scalar(20, 20, 20), thickness + 4, cv::LINE_AA);
        cv::line(camera.panel().image, p0, p1, colour, top ? thickness + 2 : thickness, cv::LINE_AA);
      }
    }
    if (a.e2 && camera.project(a.e1.translation(), p0) && camera.project(a.e2->translation(), p1)) {
      cv::line(camera.panel().image, p0, p1, colour, std::max(1, thickness / 2), cv::LINE_AA);
    }
  }
  for (const auto& pose : picture.ringed) {
    cv::Point c;
    if (!camera.project(pose.translation(), c)) continue;
    cv::circle(camera.panel().image, c, int(12 * std::sqrt(s)), cv::Scalar(255, 255, 255), 5, cv::LINE_AA);
    cv::circle(camera.panel().image, c, int(12 * std::sqrt(s)), cv::Scalar(30, 30, 30), 2, cv::LINE_AA);
  }
  detail::draw_title(image, picture.title, kTitleHeight);
  detail::draw_legend(image, legend, legend_h);
  detail::write_png(image, path);

  PictureLayout layout;
  layout.title_height = kTitleHeight;
  layout.camera_x = 0, layout.camera_y = kTitleHeight, layout.camera_scale = s;
  layout.intrinsics = camera.intrinsics();
  return layout;
}

}  // namespace afford::visualizer
