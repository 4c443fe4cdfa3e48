// afford_eval perception: the whole perception frame against labelled frames (mOSD-format PCDs,
// or the synthetic scenes' own labels).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/point_cloud.hpp"

namespace afford::eval {

// Frame name (the file's stem) -> category, from a sidecar file: one "name category" pair per
// line; blank lines and '#' comments are skipped. Throws InvalidInput naming the file and line of
// a malformed entry or a frame listed twice.
std::map<std::string, std::string> read_categories(const std::string& path);

// The categories whose objects are all of one shape, for the shape metrics: "boxes" and
// "stacked" frames hold only boxes, "cylindrical" frames only cylinders. Other categories
// ("occluded", mixed) count in every other figure.
enum class ObjectShape { Box, Cylinder, Unknown };
ObjectShape category_shape(const std::string& category);

struct PerceptionEvalOptions {
  std::string categories_file;  // empty: every frame is "uncategorised"
  std::string debug_dir;        // a PNG per frame when set
  // Curved primitives of at least this many pixels count for the precision figures (smaller
  // ones are fragments nobody plans on).
  std::size_t min_curved_pixels = 200;
  // When set, each organized frame is first made unorganized as another tool would write it:
  // its invalid points dropped and the rest (labels with them) shuffled by this seed. Perception
  // then sees an unorganized cloud, and the time figures include organizing it again.
  std::optional<std::uint64_t> unorganize_seed;
};

// The finite points of `in` in an order shuffled by `seed` (Fisher-Yates on SplitMix64), one
// row: a cloud as a merged map or a PCD with its invalid points dropped comes. Every extra channel
// (labels) is carried with its points; frame, stamp and colour flag are kept.
afford::cloud::Cloud unorganized(const afford::cloud::Cloud& in, std::uint64_t seed);

// Scores every PCD file: prints the per-category table and returns the summary (also the last
// line printed): frames scored, frames_rejected with the reason of each, and the figures over
// the frames scored — mean_purity, objects_covered_80, table_found, table_normal_err_deg_median,
// cylinders_found (recall on cylindrical frames), cylinder_radius_err_mm_median,
// cylinder_precision (share of reported cylinders on frames of known shapes whose majority is a
// cylindrical object), spurious_cylinders_per_frame (on box-only frames), the same two for
// spheres (no mOSD object is a ball), ms_per_frame_median — each with the frame count it is over.
nlohmann::json evaluate_perception_files(const std::vector<std::string>& files,
                                         const PerceptionEvalOptions& options);

// afford_eval perception --mosd DIR / --synthetic: prints the tables and the JSON line; exit code.
int evaluate_perception_mosd(const std::string& dir, const PerceptionEvalOptions& options);
int evaluate_perception_synthetic(const PerceptionEvalOptions& options);

}  // namespace afford::eval
