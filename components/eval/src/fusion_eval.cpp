#include "fusion_eval.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/affordance_hierarchy/rules.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"

namespace afford::eval {
namespace {

namespace hf = hypothesis_fusion;
namespace ah = affordance_hierarchy;
using geometry::Pose3;
using Eigen::Vector3d;

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / double(v.size());
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// ---- The synthetic sequence ----
//
// A table (top at z = 0.75 m) with three objects and their true action frames: a box with two
// grasps, a can with one grasp and one hold, a second box with two grasps that is taken away at
// half time, and four support poses on the table top. The camera moves on an arc 1.6 m from the
// table centre at 1.5 m height, sweeping 50 degrees, looking at the table; its pose is known
// (odometry) and every observation is published in the camera frame, as a camera-side extractor
// would, so fusion has to move it into the world with that frame's X_WC.
// Sensor noise, in the camera frame as a Kinect v1's: lateral sigma 3 mm, depth sigma
// 1.5 mm + 2.85 mm/m^2 z^2 (disparity noise, whole-body paper II), rotation 0.05 rad per axis.
// A visible action is detected with probability 0.9; each frame also has one false observation
// at a random place on the table top.
struct TrueAction {
  Pose3 X_WA;
  std::string label;
  bool removed = false;  // the second box's, from half time on
};

std::vector<TrueAction> true_actions() {
  const auto pose = [](double yaw, const Vector3d& p) {
    return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Vector3d::UnitX())), p);
  };
  return {
      {pose(0.0, {0.05, -0.25, 0.95}), "G-Pl", false}, {pose(M_PI / 2, {0.05, -0.15, 0.95}), "G-Pr", false},
      {pose(0.3, {0.15, 0.05, 0.88}), "G-Pr", false},  {pose(0.3, {0.15, 0.05, 0.82}), "Hd", false},
      {pose(0.0, {0.0, 0.25, 0.90}), "G-Pl", true},    {pose(M_PI / 2, {0.06, 0.30, 0.90}), "G-Pr", true},
      {pose(0.0, {-0.25, -0.25, 0.75}), "Sp", false},   {pose(0.0, {-0.25, 0.25, 0.75}), "Sp", false},
      {pose(0.0, {0.30, -0.05, 0.75}), "Sp", false},    {pose(0.0, {-0.10, 0.0, 0.75}), "Sp", false},
  };
}

Pose3 camera_pose(int frame, int frames) {
  const double sweep = 50.0 * M_PI / 180.0;
  const double theta = M_PI - 0.5 * sweep + sweep * double(frame) / double(std::max(1, frames - 1));
  const Vector3d p(1.6 * std::cos(theta), 1.6 * std::sin(theta), 1.5);
  return geometry::look_at(p, Vector3d(0.0, 0.0, 0.8));
}

// The action that `h` tracks: the nearest true action with its label within 5 cm, or -1.
int associated_action(const hf::Hypothesis& h, const std::vector<TrueAction>& actions) {
  int best = -1;
  double best_d = 0.05;
  for (std::size_t a = 0; a < actions.size(); ++a) {
    if (!h.belief(actions[a].label)) continue;
    const double d = (h.X_WA().translation() - actions[a].X_WA.translation()).norm();
    if (d < best_d) best_d = d, best = int(a);
  }
  return best;
}

struct RunResult {
  std::vector<double> single_t, single_r, fused_t, fused_r;
  int frames_to_vanish = -1;
  int id_switches = 0;
  int false_hypotheses_at_end = 0;
  int actions_tracked_at_end = 0;
  double ms_per_step = 0.0;
};

RunResult run_synthetic(int seed, int frames) {
  const std::vector<TrueAction> actions = true_actions();
  const hf::FusionParams params;
  hf::Fusion fusion(params);
  std::mt19937_64 rng{std::uint64_t(seed)};
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RunResult result;
  const int removal = frames / 2;
  std::map<std::size_t, std::uint64_t> last_id;  // action -> hypothesis id
  double step_ms = 0.0;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const Pose3 X_WC = camera_pose(f, frames);
    const Pose3 X_CW = X_WC.inverse();
    std::vector<hf::AffordanceSample> samples;
    for (const auto& a : actions) {
      if (a.removed && f >= removal) continue;
      if (!params.camera.sees(X_WC, a.X_WA.translation()) || unit(rng) > 0.9) continue;
      const Pose3 X_CA = X_CW * a.X_WA;
      const double z = X_CA.translation().z();
      const Vector3d dp(0.003 * normal(rng), 0.003 * normal(rng), (0.0015 + 0.00285 * z * z) * normal(rng));
      const Vector3d dr(0.05 * normal(rng), 0.05 * normal(rng), 0.05 * normal(rng));
      const Pose3 noisy(X_CA.rotation() * geometry::so3_exp(dr), X_CA.translation() + dp);
      samples.push_back({a.label, 0, 0.9, {1}, {noisy}});
      const Pose3 X_WO = X_WC * noisy;
      result.single_t.push_back((X_WO.translation() - a.X_WA.translation()).norm());
      result.single_r.push_back(X_WO.rotation().angularDistance(a.X_WA.rotation()));
    }
    // One false observation on the table top.
    const Pose3 clutter(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())),
                        Vector3d(-0.35 + 0.7 * unit(rng), -0.35 + 0.7 * unit(rng), 0.75));
    samples.push_back({"Sp", 0, 0.8, {2}, {X_CW * clutter}});
    std::vector<hf::ActionObservation> observations;
    hf::group_samples(samples, X_WC, observations);
    const auto start = std::chrono::steady_clock::now();
    fusion.step(t, observations, X_WC);
    step_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    // Score: per true action its hypothesis (the most existent one associated with it).
    std::map<std::size_t, const hf::Hypothesis*> tracked;
    for (const auto& h : fusion.hypotheses()) {
      const int a = associated_action(h, actions);
      if (a < 0) continue;
      auto& slot = tracked[std::size_t(a)];
      if (!slot || h.existence() > slot->existence()) slot = &h;
    }
    bool removed_alive = false;
    for (const auto& [a, h] : tracked) {
      if (actions[a].removed && f >= removal) {
        removed_alive = removed_alive || h->existence() >= 0.5;
        continue;
      }
      if (h->existence() < 0.5) continue;
      if (f >= 10) {  // once the camera has seen the scene for a third of a second
        result.fused_t.push_back((h->X_WA().translation() - actions[a].X_WA.translation()).norm());
        result.fused_r.push_back(h->X_WA().rotation().angularDistance(actions[a].X_WA.rotation()));
      }
      auto it = last_id.find(a);
      if (it != last_id.end() && it->second != h->id) ++result.id_switches;
      last_id[a] = h->id;
    }
    if (f >= removal && result.frames_to_vanish < 0 && !removed_alive) result.frames_to_vanish = f - removal + 1;
    if (f == frames - 1) {
      for (const auto& h : fusion.hypotheses()) {
        if (h.existence() >= 0.5 && associated_action(h, actions) < 0) ++result.false_hypotheses_at_end;
      }
      for (const auto& [a, h] : tracked) result.actions_tracked_at_end += (!actions[a].removed && h->existence() >= 0.5);
    }
  }
  result.ms_per_step = step_ms / frames;
  return result;
}

std::vector<std::string> pcd_files(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".pcd") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int evaluate_fusion_synthetic(const FusionEvalOptions& options) {
  require_input(options.seeds >= 1, "fusion: --seeds must be at least 1");
  require_input(options.frames >= 4, "fusion: --frames must be at least 4");
  RunResult all;
  std::vector<double> vanish, tracked, false_end, ms;
  int switches = 0;
  for (int seed = 1; seed <= options.seeds; ++seed) {
    const RunResult r = run_synthetic(seed, options.frames);
    all.single_t.insert(all.single_t.end(), r.single_t.begin(), r.single_t.end());
    all.single_r.insert(all.single_r.end(), r.single_r.begin(), r.single_r.end());
    all.fused_t.insert(all.fused_t.end(), r.fused_t.begin(), r.fused_t.end());
    all.fused_r.insert(all.fused_r.end(), r.fused_r.begin(), r.fused_r.end());
    vanish.push_back(r.frames_to_vanish < 0 ? std::nan("") : double(r.frames_to_vanish));
    switches += r.id_switches;
    tracked.push_back(r.actions_tracked_at_end);
    false_end.push_back(r.false_hypotheses_at_end);
    ms.push_back(r.ms_per_step);
    std::cout << "seed " << seed << ": position error single " << 1e3 * mean(r.single_t) << " mm, fused "
              << 1e3 * mean(r.fused_t) << " mm; removed object gone after " << r.frames_to_vanish << " frame(s); "
              << r.id_switches << " id switches; " << r.actions_tracked_at_end << "/8 static actions tracked, "
              << r.false_hypotheses_at_end << " false hypotheses at the end" << std::endl;
  }
  const bool all_vanished = std::none_of(vanish.begin(), vanish.end(), [](double v) { return std::isnan(v); });
  nlohmann::json j = {{"runs", options.seeds},
                      {"frames", options.frames},
                      {"single_frame_pos_err_mm", 1e3 * mean(all.single_t)},
                      {"fused_pos_err_mm", number_or_null(1e3 * mean(all.fused_t))},
                      {"single_frame_rot_err_deg", mean(all.single_r) * 180.0 / M_PI},
                      {"fused_rot_err_deg", number_or_null(mean(all.fused_r) * 180.0 / M_PI)},
                      {"removed_object_frames_to_vanish", all_vanished ? nlohmann::json(*std::max_element(vanish.begin(), vanish.end())) : nlohmann::json(nullptr)},
                      {"id_switches", switches},
                      {"static_actions_tracked_at_end", mean(tracked) / 8.0},
                      {"false_hypotheses_at_end", mean(false_end)},
                      {"ms_per_step", mean(ms)}};
  std::cout << j.dump() << std::endl;
  return 0;
}

int evaluate_fusion_sequence(const std::string& dir, const FusionEvalOptions&) {
  auto log = log::get("eval");
  require_input(std::filesystem::is_directory(dir), "fusion: " + dir + " is not a directory");
  const std::vector<std::string> files = pcd_files(dir);
  require_input(files.size() >= 2, "fusion: " + dir + " holds " + std::to_string(files.size()) + " PCD file(s); a sequence needs two or more");
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  const ah::Embodiment embodiment = ah::load_embodiment("armar3");
  const ah::Extractor extractor(hierarchy, embodiment, ah::ExtractionParams{});
  perception::PerceptionPipeline pipeline;
  perception::PerceptionFrame frame;
  hf::Fusion fusion{hf::FusionParams{}};
  ah::Extraction extraction, patch_extraction;
  nlohmann::json per_frame = nlohmann::json::array();
  std::map<std::uint64_t, Pose3> previous;  // id -> mean, the frame before
  std::vector<std::uint64_t> first_ids;
  std::vector<double> jitter_t, jitter_r;
  for (std::size_t f = 0; f < files.size(); ++f) {
    const cloud::Cloud cloud = cloud::decode(scene_source::read_cloud_file(files[f]));
    pipeline.process(cloud, std::nullopt, Pose3(), frame);
    std::vector<std::uint32_t> ids(frame.primitives.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
    extractor.extract(frame.primitives, extraction);
    std::vector<hf::AffordanceSample> samples;
    hf::samples_from_extraction(extraction, ids, 0, samples);
    std::vector<hf::ActionObservation> observations;
    hf::group_samples(samples, Pose3(), observations);
    const auto stats = fusion.step(f / 30.0, observations, Pose3(), 0);
    // The patches as the fusion paper's own observations (stream 2).
    std::vector<ah::PatchObservation> patches;
    for (const auto& p : frame.patches) {
      ah::PatchObservation o;
      o.id = p.id;
      o.local_curvature_frame = p.local_curvature_frame;
      o.normal = p.normal;
      o.kappa_min = p.kappa_min, o.kappa_max = p.kappa_max;
      o.area = p.area, o.radius = p.radius;
      o.primitive_id = p.primitive_id;
      patches.push_back(o);
    }
    const Eigen::Vector3d up = frame.primitives.empty() ? Eigen::Vector3d::UnitZ() : frame.primitives.front().up;
    ah::patch_heuristics(patches, up, embodiment, ah::PatchHeuristicParams{}, 0.5, patch_extraction);
    std::vector<hf::ActionObservation> patch_observations;
    hf::observations_from_patches(patches, patch_extraction, 3, Pose3(), patch_observations);
    const auto patch_stats = fusion.step(f / 30.0, patch_observations, Pose3(), 2);
    std::size_t kept = 0;
    for (const auto& h : fusion.hypotheses()) {
      auto it = previous.find(h.id);
      if (it == previous.end()) continue;
      ++kept;
      jitter_t.push_back((h.X_WA().translation() - it->second.translation()).norm());
      jitter_r.push_back(h.X_WA().rotation().angularDistance(it->second.rotation()));
    }
    const std::size_t before = previous.size();
    previous.clear();
    for (const auto& h : fusion.hypotheses()) previous.emplace(h.id, h.X_WA());
    if (f == 0) {
      for (const auto& h : fusion.hypotheses()) first_ids.push_back(h.id);
    }
    std::cout << std::filesystem::path(files[f]).filename().string() << ": " << frame.primitives.size() << " primitives, "
              << observations.size() << " affordance and " << patch_observations.size() << " patch observations; "
              << stats.matched + patch_stats.matched << " matched, " << stats.created + patch_stats.created << " new, "
              << stats.removed + patch_stats.removed << " removed; " << fusion.hypotheses().size() << " hypotheses, "
              << kept << " of the previous frame's " << before << " kept" << std::endl;
    per_frame.push_back({{"file", std::filesystem::path(files[f]).filename().string()},
                         {"observations", observations.size() + patch_observations.size()},
                         {"matched", stats.matched + patch_stats.matched},
                         {"created", stats.created + patch_stats.created},
                         {"hypotheses", fusion.hypotheses().size()},
                         {"kept_from_previous", kept}});
  }
  std::size_t first_kept = 0;
  for (const auto& h : fusion.hypotheses()) first_kept += std::count(first_ids.begin(), first_ids.end(), h.id);
  nlohmann::json j = {{"frames", files.size()},
                      {"hypotheses_first_frame", first_ids.size()},
                      {"first_frame_ids_kept_to_last", first_ids.empty() ? 0.0 : double(first_kept) / double(first_ids.size())},
                      {"pose_jitter_mm_mean", number_or_null(1e3 * mean(jitter_t))},
                      {"pose_jitter_deg_mean", number_or_null(mean(jitter_r) * 180.0 / M_PI)},
                      {"per_frame", per_frame}};
  std::cout << j.dump() << std::endl;
  return 0;
}

}  // namespace afford::eval
