// Scoring the affordance hierarchy against ground truth.
//
// Synthetic scenes: a pose lies on the object whose exact surface (the scene's boxes, cylinders
// and spheres) is nearest to it, if within on_object_tolerance. A pose of label L is correct when
// its object expects L, where an object expecting L also expects what L implies in the hierarchy:
// the lower affordances of L's product (Sp = G-Pl * ...: a support pose is a platform grasp) and
// every max over L (G = max{G-Pl, G-Pr}). Bimanual poses need both hands on such an object.
// Scored per scene are the labels its annotations imply (a scene annotating no bimanual grasp
// does not judge them); objects annotated with nothing (table legs, the valve's hub) are not
// judged either. Precision is over all scored poses (precision_macro: the mean of the labels'
// precisions, which the many plane poses do not dominate); recall over the annotated (object,
// label) pairs of objects in view (>= 200 labelled pixels): found when >= 1 correct pose has it.
//
// mOSD: frames are processed in the camera frame, up from the table (perception's choose_up).
// A pose is on the region whose labelled pixel, within 3 px of its projection, has a depth within
// 2 cm of the pose's; intrinsics are fitted to the organized cloud (cloud::fit_intrinsics).
#include "affordance_eval.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/common/cloud_intrinsics.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/evaluation.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "afford/visualizer/render.hpp"
#include "perception_eval.hpp"

namespace afford::eval {
namespace {

namespace ah = affordance_hierarchy;
using Eigen::Vector3d;

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
nlohmann::json fraction(std::size_t a, std::size_t b) {
  return b ? nlohmann::json(double(a) / double(b)) : nlohmann::json(nullptr);
}

// The labels `expected` implies (see the top of this file).
std::set<std::string> implied(const ah::Hierarchy& h, const std::vector<std::string>& expected) {
  std::set<std::string> out(expected.begin(), expected.end());
  for (bool grown = true; grown;) {
    grown = false;
    for (const auto& d : h.definitions()) {
      std::vector<std::string> add;
      if (out.count(d.label)) {
        for (const auto& t : d.product) {
          if (t.kind == ah::Term::Kind::Affordance || t.kind == ah::Term::Kind::Each) add.push_back(t.name);
        }
      }
      if (d.is_max &&
          std::any_of(d.max_of.begin(), d.max_of.end(), [&](const auto& m) { return out.count(m) > 0; })) {
        add.push_back(d.label);
      }
      for (const auto& a : add) grown = out.insert(a).second || grown;
    }
  }
  return out;
}

// Unsigned distance from p to a shape's surface.
double distance_to(const scene_source::Shape& s, const Vector3d& p_W) {
  const Vector3d p = s.X_WS.inverse() * p_W;
  using Kind = scene_source::Shape::Kind;
  if (s.kind == Kind::Sphere) return std::abs(p.norm() - s.size.x());
  Eigen::Vector3d q;
  if (s.kind == Kind::Box) {
    q = p.cwiseAbs() - s.size;
  } else {
    q = Vector3d(std::hypot(p.x(), p.y()) - s.size.x(), std::abs(p.z()) - s.size.z(), -1e9);
  }
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return std::abs(outside + inside);
}

// The object a position lies on (0: none within the tolerance).
std::uint32_t object_at(const scene_source::Scene& scene, const Vector3d& p, double tolerance) {
  std::uint32_t best = 0;
  double best_d = tolerance;
  for (const auto& s : scene.shapes) {
    const double d = distance_to(s, p);
    if (d <= best_d) best_d = d, best = s.object;
  }
  return best;
}

struct LabelTally {
  std::size_t poses = 0, correct = 0, expected = 0, found = 0;
};

// Visible pixels per object of a synthetic frame (its label channel).
std::map<std::uint32_t, std::size_t> visible_pixels(const cloud::Cloud& cloud) {
  std::map<std::uint32_t, std::size_t> pixels;
  if (const auto* label = cloud.find_extra("label")) {
    for (std::size_t i = 0; i < label->values.size(); ++i) {
      if (std::isfinite(cloud.points[i].z) && label->values[i] >= 10)
        pixels[std::uint32_t(label->values[i]) / 10]++;
    }
  }
  return pixels;
}

// One scene's extraction against its ground truth, per label: poses, poses on an object that
// affords the label (hierarchy-implied labels included), and expected (object, label) pairs found
// on objects of at least 200 visible pixels.
std::map<std::string, LabelTally> score_scene(const std::string& name, const scene_source::Scene& scene,
                                              const cloud::Cloud& cloud, const ah::Extraction& out,
                                              const ah::Hierarchy& hierarchy,
                                              const AffordanceEvalOptions& options) {
  auto log = log::get("eval");
  std::map<std::uint32_t, std::set<std::string>> expects;  // object -> implied labels
  std::set<std::string> scored;
  for (const auto& o : scene.objects) {
    if (o.expected_affordances.empty()) continue;
    expects[o.id] = implied(hierarchy, o.expected_affordances);
    scored.insert(expects[o.id].begin(), expects[o.id].end());
  }
  const auto annotated = [&](std::uint32_t o) {
    const auto it =
        std::find_if(scene.objects.begin(), scene.objects.end(), [&](const auto& x) { return x.id == o; });
    return it != scene.objects.end() && !it->expected_affordances.empty();
  };
  std::map<std::pair<std::uint32_t, std::string>, bool> found;
  std::map<std::string, LabelTally> tally;
  std::map<std::pair<std::string, std::uint32_t>, std::size_t> wrong;  // (label, object) of wrong poses
  for (const auto& a : out.affordances) {
    const std::string& label = out.label(a);
    if (!scored.count(label)) continue;
    const std::uint32_t o1 = object_at(scene, out.e1(a).translation(), options.on_object_tolerance);
    const std::uint32_t o2 =
        a.bimanual() ? object_at(scene, out.e2(a).translation(), options.on_object_tolerance) : o1;
    // Judged unless both hands are on unannotated objects; on nothing is wrong.
    if (!(o1 == 0 || o2 == 0 || annotated(o1) || annotated(o2))) continue;
    const bool correct = o1 != 0 && o1 == o2 && expects.count(o1) && expects[o1].count(label);
    if (!correct) wrong[{label, o1 == o2 ? o1 : 1000 + o1}]++;
    auto& t = tally[label];
    ++t.poses;
    t.correct += correct;
    if (correct) found[{o1, label}] = true;
  }
  auto pixels = visible_pixels(cloud);
  for (const auto& o : scene.objects) {
    if (pixels[o.id] < 200) continue;
    for (const auto& label : o.expected_affordances) {
      auto& t = tally[label];
      ++t.expected;
      t.found += found.count({o.id, label}) > 0;
      if (!found.count({o.id, label})) log->info("{}: no {} pose on {}", name, label, o.name);
    }
  }
  for (const auto& [key, count] : wrong) {
    std::string object = "nothing";
    for (const auto& o : scene.objects) {
      if (o.id == key.second % 1000) object = o.name;
    }
    if (key.second >= 1000) object += " and another";
    log->debug("{}: {} {} poses on {}", name, count, key.first, object);
  }
  return tally;
}

// The per-label table, and the figures over all labels as JSON.
nlohmann::json label_table(const std::map<std::string, LabelTally>& by_label,
                           const AffordanceEvalOptions& options, const std::vector<double>& milliseconds) {
  std::cout << std::left << std::setw(12) << "label" << std::right << std::setw(9) << "poses" << std::setw(11)
            << "precision" << std::setw(10) << "expected" << std::setw(8) << "recall"
            << "\n";
  std::size_t poses = 0, correct = 0, expected = 0, found = 0;
  double precision_sum = 0.0;
  std::size_t precision_labels = 0;
  nlohmann::json per_label = nlohmann::json::object();
  const auto show = [](std::size_t a, std::size_t b) {
    std::ostringstream s;
    if (b == 0)
      s << "-";
    else
      s << std::fixed << std::setprecision(3) << double(a) / double(b);
    return s.str();
  };
  for (const auto& [label, t] : by_label) {
    poses += t.poses, correct += t.correct, expected += t.expected, found += t.found;
    if (t.poses > 0) precision_sum += double(t.correct) / double(t.poses), ++precision_labels;
    std::cout << std::left << std::setw(12) << label << std::right << std::setw(9) << t.poses << std::setw(11)
              << show(t.correct, t.poses) << std::setw(10) << t.expected << std::setw(8)
              << show(t.found, t.expected) << "\n";
    per_label[label] = {{"precision", fraction(t.correct, t.poses)},
                        {"recall", fraction(t.found, t.expected)}};
  }
  return {{"scenes", scene_source::scene_names().size()},
          {"threshold", options.threshold},
          {"precision", fraction(correct, poses)},
          {"recall", fraction(found, expected)},
          {"precision_macro", precision_labels ? nlohmann::json(precision_sum / double(precision_labels))
                                               : nlohmann::json(nullptr)},
          {"poses_scored", poses},
          {"pairs_expected", expected},
          {"ms_per_frame_median", median(milliseconds)},
          {"per_label", per_label}};
}

}  // namespace

int evaluate_affordances_synthetic(const AffordanceEvalOptions& options) {
  auto log = log::get("eval");
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  const ah::Embodiment embodiment = ah::load_embodiment(options.embodiment);
  ah::ExtractionParams xp;
  xp.threshold = options.threshold;
  const ah::Extractor extractor(hierarchy, embodiment, xp);
  std::map<std::string, LabelTally> by_label;
  std::vector<double> milliseconds;
  for (const auto& name : scene_source::scene_names()) {
    const scene_source::Scene scene = scene_source::make_scene(name);
    scene_source::SceneSourceParams source_params;
    source_params.scene = name;
    scene_source::FrameSource source(source_params);
    const auto cloud = cloud::decode(source.frame(0).cloud);
    perception::PerceptionParams pp;
    pp.up = {0, 0, 1};
    perception::PerceptionPipeline pipeline(pp);
    perception::PerceptionFrame frame;
    pipeline.process(cloud, std::nullopt, source.X_WC(), frame);
    ah::Extraction out;
    const auto start = std::chrono::steady_clock::now();
    extractor.extract(frame.primitives, out);
    milliseconds.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    std::size_t poses = 0, correct = 0;
    for (const auto& [label, t] : score_scene(name, scene, cloud, out, hierarchy, options)) {
      poses += t.poses, correct += t.correct;
      auto& all = by_label[label];
      all.poses += t.poses, all.correct += t.correct, all.expected += t.expected, all.found += t.found;
      if (t.poses > t.correct)
        log->debug("{}: {} of {} {} poses off their objects", name, t.poses - t.correct, t.poses, label);
    }
    log->info("{}: {} primitives, {} affordances >= {}, {} scored, precision {:.3f}, {:.1f} ms", name,
              frame.primitives.size(), out.affordances.size(), options.threshold, poses,
              poses ? double(correct) / double(poses) : std::nan(""), milliseconds.back());
  }
  std::cout << label_table(by_label, options, milliseconds).dump() << std::endl;
  return 0;
}

namespace {

// Pixels of a kind (an integral image's count) within a square around (u, v).
struct CountImage {
  int w = 0, h = 0;
  std::vector<std::int32_t> sum;
  template <class Counts>
  CountImage(int width, int height, Counts&& counts)
      : w(width), h(height), sum((w + 1) * std::size_t(h + 1), 0) {
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        sum[(v + 1) * std::size_t(w + 1) + u + 1] =
            int(counts(std::size_t(v) * w + u)) + at(v, u + 1) + at(v + 1, u) - at(v, u);
      }
    }
  }
  std::int32_t at(int y, int x) const { return sum[y * std::size_t(w + 1) + x]; }
  std::int32_t within(int u, int v, int r) const {
    const int u0 = std::max(0, u - r), u1 = std::min(w, u + r + 1), v0 = std::max(0, v - r),
              v1 = std::min(h, v + r + 1);
    return u1 > u0 && v1 > v0 ? at(v1, u1) - at(v0, u1) - at(v1, u0) + at(v0, u0) : 0;
  }
};

void add(PrismaticTally& into, const PrismaticTally& t) {
  into.poses += t.poses, into.on_objects += t.on_objects, into.on_table_rim += t.on_table_rim;
  into.inside_table += t.inside_table, into.in_free_space += t.in_free_space, into.hidden += t.hidden;
}

nlohmann::json to_json(const PrismaticTally& t) {
  return {{"poses", t.poses},
          {"on_objects", fraction(t.on_objects, t.poses)},
          {"on_table_rim", fraction(t.on_table_rim, t.poses)},
          {"inside_table", fraction(t.inside_table, t.poses)},
          {"in_free_space", fraction(t.in_free_space, t.poses)},
          {"hidden", fraction(t.hidden, t.poses)}};
}

// A labelled frame as the scoring sees it: regions (1 = table, k = object k), the fitted camera,
// and counts of "not table" and "beyond the table" pixels around any pixel.
struct LabelledView {
  LabelledView(const cloud::Cloud& c, std::vector<std::uint32_t> r, const domain::CameraIntrinsics& k)
      : cloud(c),
        regions(std::move(r)),
        projection(k),
        w(int(c.points.width)),
        h(int(c.points.height)),
        // "Far from the table's edges": no other pixel near; "by its rim": a pixel that is
        // neither table nor object near (a table's foot of an object is not its rim).
        not_table(w, h, [&](std::size_t i) { return !(regions[i] == 1 && valid(i)); }),
        beyond_table(w, h, [&](std::size_t i) { return regions[i] == 0 || !valid(i); }) {}

  bool valid(std::size_t i) const { return std::isfinite(cloud.points[i].z); }

  // The region of the pixel within 3 px of p's projection (u0, v0) whose depth is nearest p's,
  // within 2 cm; 0 for none.
  std::uint32_t region_of(const Vector3d& p, int& u0, int& v0) const {
    if (!(p.z() > 0)) return 0;
    u0 = int(std::lround(projection.fx * p.x() / p.z() + projection.cx));
    v0 = int(std::lround(projection.fy * p.y() / p.z() + projection.cy));
    std::uint32_t best = 0;
    double best_dz = 0.02;
    for (int dv = -3; dv <= 3; ++dv) {
      for (int du = -3; du <= 3; ++du) {
        const int u = u0 + du, v = v0 + dv;
        if (u < 0 || v < 0 || u >= w || v >= h) continue;
        const std::size_t i = std::size_t(v) * w + u;
        const double dz = std::abs(cloud.points[i].z - p.z());
        if (regions[i] != 0 && dz <= best_dz) best_dz = dz, best = regions[i];
      }
    }
    return best;
  }

  const cloud::Cloud& cloud;
  const std::vector<std::uint32_t> regions;
  const domain::CameraIntrinsics projection;
  const int w, h;
  const CountImage not_table, beyond_table;
};

// What a frame's Sp, G-Pl and G-Pr poses say: support on the table, the objects with a grasp,
// where the prismatic grasps lie, and whether one lies well inside the table.
struct FramePoses {
  bool support_found = false, inside_table = false;
  std::set<std::uint32_t> with_grasp;
  PrismaticTally tally;
};

FramePoses judge_poses(const ah::Extraction& out, const LabelledView& view) {
  FramePoses f;
  for (const auto& a : out.affordances) {
    const std::string& label = out.label(a);
    int u = 0, v = 0;
    const Vector3d t = out.e1(a).translation();
    const std::uint32_t region = view.region_of(t, u, v);
    if (label == "Sp" && region == 1) f.support_found = true;
    if (label != "G-Pl" && label != "G-Pr") continue;
    if (region > 1) f.with_grasp.insert(region);
    if (label != "G-Pr") continue;
    ++f.tally.poses;
    if (region > 1) {
      ++f.tally.on_objects;
    } else if (region == 1) {
      const int r = int(std::ceil(0.10 * view.projection.fx / t.z()));  // 10 cm in pixels at this depth
      if (view.beyond_table.within(u, v, r) > 0) {
        ++f.tally.on_table_rim;
      } else {
        ++f.tally.inside_table;
        f.inside_table = f.inside_table || view.not_table.within(u, v, r) == 0;
      }
    } else {
      // On nothing labelled: where the camera saw a surface 2 cm or more beyond the pose, it saw
      // through the pose's place; else the pose is hidden (behind what was seen, or no depth).
      const bool in_image = u >= 0 && v >= 0 && u < view.w && v < view.h;
      const std::size_t i = in_image ? std::size_t(v) * view.w + u : 0;
      const bool seen_through = in_image && view.valid(i) && view.cloud.points[i].z - t.z() >= 0.02;
      ++(seen_through ? f.tally.in_free_space : f.tally.hidden);
    }
  }
  return f;
}

// Objects (of at least 200 labelled points) that fit the hand, with their extents along their
// principal axes (ascending variance: e(2) the longest). Fits clearly (1 cm from the sigmoids'
// thresholds): a face along two of its extents with one >= beta_B and the other <= beta_S
// (prismatic) or >= beta_L (platform).
std::map<std::uint32_t, Vector3d> objects_that_fit(const cloud::Cloud& cloud,
                                                   const std::vector<std::uint32_t>& regions,
                                                   const ah::Embodiment& embodiment) {
  std::map<std::uint32_t, std::vector<Vector3d>> points;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& p = cloud.points[i];
    if (regions[i] > 1 && std::isfinite(p.z)) points[regions[i]].emplace_back(p.x, p.y, p.z);
  }
  std::map<std::uint32_t, Vector3d> out;
  for (const auto& [region, pts] : points) {
    if (pts.size() < 200) continue;
    Vector3d mean = Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= double(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Vector3d lo = Vector3d::Constant(1e9), hi = Vector3d::Constant(-1e9);
    for (const auto& p : pts) {
      const Vector3d q = es.eigenvectors().transpose() * (p - mean);
      lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
    const Vector3d e = hi - lo;
    bool fits = false;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i == j || e(i) < embodiment.hand_breadth + 0.01) continue;
        if (e(j) <= embodiment.hand_span - 0.01 || e(j) >= embodiment.hand_length + 0.01) fits = true;
      }
    }
    if (fits) out[region] = e;
  }
  return out;
}

}  // namespace

MosdAffordanceScores score_affordances_mosd(const std::vector<std::string>& files,
                                            const AffordanceEvalOptions& options) {
  auto log = log::get("eval");
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  const ah::Embodiment embodiment = ah::load_embodiment(options.embodiment);
  ah::ExtractionParams xp;
  xp.threshold = options.threshold;
  const ah::Extractor extractor(hierarchy, embodiment, xp);
  const auto categories = options.categories_file.empty() ? std::map<std::string, std::string>{}
                                                          : read_categories(options.categories_file);
  perception::PerceptionPipeline pipeline;
  perception::PerceptionFrame frame;
  ah::Extraction out;
  MosdAffordanceScores scores;
  std::size_t done = 0;
  for (const auto& file : files) {
    cloud::Cloud cloud;
    try {
      cloud = cloud::decode(scene_source::read_cloud_file(file));
    } catch (const InvalidInput& e) {
      log->error("{}", e.what());
      continue;
    }
    const std::string name = std::filesystem::path(file).stem().string();
    const auto category = categories.find(name);
    const bool boxes_only =
        category != categories.end() && category_shape(category->second) == ObjectShape::Box;
    auto regions = perception::mosd_regions(cloud);  // 1 = table, k = object k
    pipeline.process(cloud, std::nullopt, geometry::Pose3(), frame);
    const auto start = std::chrono::steady_clock::now();
    extractor.extract(frame.primitives, out, {"Sp", "G-Pl", "G-Pr"});
    scores.milliseconds.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    ++scores.frames;
    domain::CameraIntrinsics projection;
    try {
      projection = cloud::fit_intrinsics(cloud);
    } catch (const InvalidInput& e) {
      log->error("{}: {}; frame skipped", name, e.what());
      continue;
    }
    const LabelledView view(cloud, std::move(regions), projection);
    const FramePoses f = judge_poses(out, view);
    add(scores.prismatic, f.tally);
    if (boxes_only) add(scores.prismatic_box_frames, f.tally), ++scores.box_frames;
    scores.support_on_table += f.support_found;
    scores.frames_with_grasp_inside_table += f.inside_table;
    if (!f.support_found) log->info("{}: no Sp pose on the table", name);
    if (f.tally.in_free_space > 0)
      log->debug("{}: {} of {} G-Pr poses in seen free space", name, f.tally.in_free_space, f.tally.poses);
    for (const auto& [region, e] : objects_that_fit(cloud, view.regions, embodiment)) {
      ++scores.graspable_objects;
      scores.grasped_objects += f.with_grasp.count(region) > 0;
      if (!f.with_grasp.count(region)) {
        log->info("{}: object {} ({:.0f} x {:.0f} x {:.0f} mm) has no grasp", name, region, e(2) * 1000,
                  e(1) * 1000, e(0) * 1000);
      }
    }
    if (++done % 10 == 0) log->info("{} / {} frames", done, files.size());
  }
  return scores;
}

int evaluate_affordances_mosd(const std::string& dir, const AffordanceEvalOptions& options) {
  const auto files = scene_source::list_directory_frames(dir);
  if (files.empty()) throw InvalidInput(dir + ": no PCD files");
  const MosdAffordanceScores s = score_affordances_mosd(files, options);
  nlohmann::json j = {{"frames", s.frames},
                      {"threshold", options.threshold},
                      {"support_on_table", fraction(s.support_on_table, s.frames)},
                      {"graspable_objects", s.graspable_objects},
                      {"graspable_objects_with_grasp", fraction(s.grasped_objects, s.graspable_objects)},
                      {"frames_with_grasp_inside_table", s.frames_with_grasp_inside_table},
                      {"prismatic", to_json(s.prismatic)},
                      {"box_frames", s.box_frames},
                      {"prismatic_box_frames", to_json(s.prismatic_box_frames)},
                      {"ms_per_frame_median", median(s.milliseconds)}};
  std::cout << j.dump() << std::endl;
  return 0;
}

}  // namespace afford::eval
