// Drawing affordances as the hierarchy paper's Figs. 10-12 do: every sampled end-effector pose a
// short line (along its grasp direction z, ending at the contact) coloured from red (certainty
// 0) to green (1), very low certainties omitted, the two hands of a bimanual pose joined by a
// line of the pair's colour — over the scene's points, to a PNG (markers.hpp: as a MarkerArray for
// rviz2).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "afford/common/cloud_intrinsics.hpp"
#include "afford/common/geometry.hpp"

namespace afford::cloud {
struct Cloud;  // afford/common/point_cloud.hpp; kept out of this header to keep PCL out
}  // namespace afford::cloud

namespace afford::visualizer {

struct DrawnAffordance {
  std::string label;
  geometry::Pose3 e1;
  std::optional<geometry::Pose3> e2;
  double certainty = 0.0;
};

struct RenderParams {
  std::vector<std::string> labels;  // draw only these (empty: all)
  double min_certainty = 0.05;      // "very low certainties are omitted" (Fig. 10)
  double line_length = 0.04;        // a pose's line [m]
  double scale = 2.0;               // PNG pixels per cloud pixel
  double spacing = 0.0;             // one pose per label and cube of this side [m], the most certain (0: all)
  bool panels = false;              // PNG: one panel per label, side by side, each captioned
  bool crop = false;                // PNG: show only around what is drawn

  template <class Visitor>
  void visit(Visitor& v) {
    v("labels", labels, "affordance labels to draw (empty: all)");
    v("min_certainty", min_certainty, "omit certainties below this");
    v("line_length", line_length, "length of a pose's line [m]");
    v("scale", scale, "PNG pixels per cloud pixel");
    v("spacing", spacing, "draw one pose per label and cube of this side [m], the most certain (0: all)");
    v("panels", panels, "PNG: one panel per label (the labels asked for, else those present), side by side");
    v("crop", crop,
      "PNG: show only the part of the view around the drawn affordances (the same for every panel)");
  }
};

// A polyline in the world frame (e.g. the path of a hand), drawn in colour 0xRRGGBB.
struct DrawnPath {
  std::vector<Eigen::Vector3d> points;
  std::uint32_t color = 0x2060FF;
};

// A pose's line: from `length` back along its z (out of the surface) to the contact.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> pose_line(const geometry::Pose3& e, double length) {
  const Eigen::Vector3d t = e.translation();
  return {t - length * e.rotation_matrix().col(2), t};
}

// The affordances drawn, by index: those wanted (label, min_certainty), thinned by `spacing`,
// least certain first, so the certain ones end on top.
std::vector<std::size_t> drawing_order(const std::vector<DrawnAffordance>& affordances,
                                       const RenderParams& params);

// Red (0) to green (1), as r, g, b in [0, 1].
void certainty_colour(double certainty, double& r, double& g, double& b);

// The affordances (world frame) over the organized cloud (camera frame, X_WC its pose) to a PNG;
// intrinsics are fitted to the cloud. With `panels`, one view per label side by side, each with a
// caption naming the label and its count, as the paper's figures show one certainty function
// each. Throws InvalidInput when the cloud is not organized or the file cannot be written.
// With `crop`, every panel shows the same part of the view: around the affordances drawn in any
// of them, with a margin, at the view's aspect ratio. Returns the number of affordances drawn
// (summed over panels). `paths` are drawn on top.
std::size_t render_png(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                       const std::vector<DrawnAffordance>& affordances, const RenderParams& params,
                       const std::string& path, const std::vector<DrawnPath>& paths = {});

}  // namespace afford::visualizer
