#include "fusion_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"
#include "afford/hypothesis_fusion/patch_heuristics.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/tools/extraction_samples.hpp"

namespace afford::eval {
namespace {

namespace hf = hypothesis_fusion;
namespace ah = affordance_hierarchy;
using Eigen::Vector3d;
using geometry::Pose3;

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / double(v.size());
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// ---- The synthetic sequence ----
//
// A table (top at z = 0.75 m) with three objects and their true action frames: a box with two
// grasps, a can with a grasp and a hold, and a second box with two grasps that is taken away at
// half time; and a 7 x 7 grid of support poses on the table top, 10 cm apart, those under an
// object hidden while it stands there. The camera moves on an arc 1.6 m from the table centre at
// 1.5 m height, sweeping 50 degrees, looking at the table; its pose is known (odometry) and every
// observation is published in the camera frame, as a camera-side extractor would, so fusion has
// to move it into the world with that frame's X_WC.
// Sensor noise, in the camera frame as a Kinect v1's: lateral sigma 3 mm, depth sigma
// 1.5 mm + 2.85 mm/m^2 z^2 (disparity noise, whole-body paper II), rotation 0.05 rad per axis; the
// filter is told 3 mm lateral, 3 mm + 2.85 mm/m^2 z^2 along the ray and 0.05 rad. A visible action
// is detected with probability 0.9; each frame also has one false observation at a random place
// on the table top at least 5 cm from every true action.
struct TrueAction {
  Pose3 X_WA;
  std::string label;
  int object = -1;  // the object it belongs to (-1: the table)
};

struct Footprint {
  Eigen::Vector2d centre, half;
  bool removed;  // taken away at half time
};

const std::vector<Footprint>& footprints() {
  static const std::vector<Footprint> f = {{{0.05, -0.2}, {0.05, 0.1}, false},
                                           {{0.15, 0.05}, {0.04, 0.04}, false},
                                           {{0.03, 0.275}, {0.06, 0.06}, true}};
  return f;
}

std::vector<TrueAction> true_actions() {
  const auto pose = [](double yaw, const Vector3d& p) {
    return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(M_PI, Vector3d::UnitX())),
                 p);
  };
  std::vector<TrueAction> a = {
      {pose(0.0, {0.05, -0.25, 0.95}), "G-Pl", 0}, {pose(M_PI / 2, {0.05, -0.15, 0.95}), "G-Pr", 0},
      {pose(0.3, {0.15, 0.05, 0.88}), "G-Pr", 1},  {pose(0.3, {0.15, 0.05, 0.82}), "Hd", 1},
      {pose(0.0, {0.0, 0.25, 0.90}), "G-Pl", 2},   {pose(M_PI / 2, {0.06, 0.30, 0.90}), "G-Pr", 2}};
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) a.push_back({pose(0.0, {0.1 * i, 0.1 * j, 0.75}), "Sp", -1});
  }
  return a;
}

bool removed_object(const TrueAction& a) {
  return a.object >= 0 && footprints()[std::size_t(a.object)].removed;
}

// Present at frame f and not hidden under an object standing there.
bool observable(const TrueAction& a, int f, int removal) {
  if (removed_object(a)) return f < removal;
  if (a.object >= 0) return true;
  const Eigen::Vector2d p = a.X_WA.translation().head<2>();
  for (const auto& fp : footprints()) {
    if (fp.removed && f >= removal) continue;
    if (((p - fp.centre).cwiseAbs() - fp.half).maxCoeff() < 0.02) return false;
  }
  return true;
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
  int actions_static = 0;
  double ms_per_step = 0.0;
};

// The simulated sensor of one frame: each true action in view seen with 90 % probability, its
// pose with the camera's noise (the single-frame errors go to `result`), and one false
// observation on the table top, at least 5 cm from every true action (else it would be a true
// observation).
class SimulatedSensor {
 public:
  explicit SimulatedSensor(int seed) : rng_{std::uint64_t(seed)} {}

  std::vector<hf::AffordanceSample> frame(const std::vector<TrueAction>& actions, int f, int removal,
                                          const Pose3& X_WC, const hf::FusionParams& params,
                                          RunResult& result) {
    const Pose3 X_CW = X_WC.inverse();
    std::vector<hf::AffordanceSample> samples;
    for (const auto& a : actions) {
      if (!observable(a, f, removal)) continue;
      if (!params.camera.sees(X_WC, a.X_WA.translation()) || unit_(rng_) > 0.9) continue;
      const Pose3 X_CA = X_CW * a.X_WA;
      const double z = X_CA.translation().z();
      const Vector3d dp(0.003 * normal_(rng_), 0.003 * normal_(rng_),
                        (0.0015 + 0.00285 * z * z) * normal_(rng_));
      const Vector3d dr(0.05 * normal_(rng_), 0.05 * normal_(rng_), 0.05 * normal_(rng_));
      const Pose3 noisy(X_CA.rotation() * geometry::so3_exp(dr), X_CA.translation() + dp);
      samples.push_back({a.label, 0, 0.9, {1}, {noisy}, 0});
      const Pose3 X_WO = X_WC * noisy;
      result.single_t.push_back((X_WO.translation() - a.X_WA.translation()).norm());
      result.single_r.push_back(X_WO.rotation().angularDistance(a.X_WA.rotation()));
    }
    Vector3d p_clutter;
    do {
      p_clutter = Vector3d(-0.35 + 0.7 * unit_(rng_), -0.35 + 0.7 * unit_(rng_), 0.75);
    } while (std::any_of(actions.begin(), actions.end(), [&](const TrueAction& a) {
      return (a.X_WA.translation() - p_clutter).norm() < 0.05;
    }));
    const Pose3 clutter(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())), p_clutter);
    samples.push_back({"Sp", 0, 0.8, {2}, {X_CW * clutter}, 0});
    return samples;
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
};

// AFFORD_EVAL_TRACE: each step's counts; AFFORD_EVAL_WATCH=<id>: one hypothesis per frame.
void trace_step(int f, const hf::FusionStats& stats, const hf::Fusion& fusion) {
  if (std::getenv("AFFORD_EVAL_TRACE")) {
    std::cout << "  frame " << f << ": " << stats.observations << " observations, " << stats.matched
              << " matched, " << stats.created << " new, " << stats.duplicates << " duplicates, "
              << stats.missed << " missed, " << stats.removed << " removed, " << stats.hypotheses
              << " hypotheses" << std::endl;
  }
  if (const char* watch = std::getenv("AFFORD_EVAL_WATCH")) {
    for (const auto& h : fusion.hypotheses()) {
      if (h.id != std::stoull(watch)) continue;
      std::cout << "  frame " << f << ": hypothesis " << h.id << " existence " << h.existence()
                << " last seen frame " << std::lround(h.last_seen * 30.0) << " at "
                << h.X_WA().translation().transpose() << " sigma " << std::sqrt(h.filter.covariance()(3, 3))
                << std::endl;
    }
  }
}

// Per true action the hypothesis a consumer keeps seeing for it, the oldest one associated with
// it; `removed_alive` says whether the removed object's is still believed.
std::map<std::size_t, const hf::Hypothesis*> tracked_actions(const hf::Fusion& fusion,
                                                             const std::vector<TrueAction>& actions, int f,
                                                             int removal, bool& removed_alive) {
  std::map<std::size_t, const hf::Hypothesis*> tracked;
  removed_alive = false;
  for (const auto& h : fusion.hypotheses()) {
    const int a = associated_action(h, actions);
    if (a < 0) continue;
    if (removed_object(actions[std::size_t(a)]) && f >= removal && h.existence() >= 0.5) removed_alive = true;
    auto& slot = tracked[std::size_t(a)];
    if (!slot || h.first_seen < slot->first_seen || (h.first_seen == slot->first_seen && h.id < slot->id))
      slot = &h;
  }
  return tracked;
}

// The fused errors of the actions fused over 10 frames or more, and the id switches.
void score_tracked(const std::map<std::size_t, const hf::Hypothesis*>& tracked, const hf::Fusion& fusion,
                   const std::vector<TrueAction>& actions, int f, int removal,
                   std::map<std::size_t, std::uint64_t>& last_id, RunResult& result) {
  for (const auto& [a, h] : tracked) {
    if (removed_object(actions[a]) && f >= removal) continue;
    if (h->existence() >= 0.5 && f - int(std::lround(h->first_seen * 30.0)) >= 10) {
      result.fused_t.push_back((h->X_WA().translation() - actions[a].X_WA.translation()).norm());
      result.fused_r.push_back(h->X_WA().rotation().angularDistance(actions[a].X_WA.rotation()));
    }
    auto it = last_id.find(a);
    if (it != last_id.end() && it->second != h->id) {
      ++result.id_switches;
      if (std::getenv("AFFORD_EVAL_TRACE")) {
        bool old_alive = false;
        for (const auto& o : fusion.hypotheses()) old_alive = old_alive || o.id == it->second;
        std::cout << "  frame " << f << ": action " << a << " (" << actions[a].label
                  << ") now tracked by hypothesis " << h->id << " (first seen frame "
                  << std::lround(h->first_seen * 30.0) << "), was " << it->second
                  << (old_alive ? " (still alive)" : " (removed)") << std::endl;
      }
    }
    last_id[a] = h->id;
  }
}

RunResult run_synthetic(int seed, int frames) {
  const std::vector<TrueAction> actions = true_actions();
  hf::FusionParams params;
  params.measurement_sigma_position = 0.003;
  params.measurement_depth_coefficient = 0.00285;
  params.measurement_sigma_rotation = 0.05;
  hf::Fusion fusion(params);
  SimulatedSensor sensor(seed);
  RunResult result;
  const int removal = frames / 2;
  std::map<std::size_t, std::uint64_t> last_id;  // action -> hypothesis id
  double step_ms = 0.0;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const Pose3 X_WC = camera_pose(f, frames);
    const std::vector<hf::AffordanceSample> samples = sensor.frame(actions, f, removal, X_WC, params, result);
    std::vector<hf::ActionObservation> observations;
    hf::observations_from_samples(samples, X_WC, observations);
    const auto start = std::chrono::steady_clock::now();
    const auto stats = fusion.step(t, observations, X_WC);
    trace_step(f, stats, fusion);
    step_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    bool removed_alive = false;
    const auto tracked = tracked_actions(fusion, actions, f, removal, removed_alive);
    score_tracked(tracked, fusion, actions, f, removal, last_id, result);
    if (f >= removal && result.frames_to_vanish < 0 && !removed_alive)
      result.frames_to_vanish = f - removal + 1;
    if (f == frames - 1) {
      for (const auto& h : fusion.hypotheses()) {
        const bool old_enough = t - h.first_seen >= 5.0 / 30.0 - 1e-9;
        if (h.existence() >= 0.5 && old_enough && associated_action(h, actions) < 0)
          ++result.false_hypotheses_at_end;
      }
      for (const auto& [a, h] : tracked)
        result.actions_tracked_at_end += !removed_object(actions[a]) && h->existence() >= 0.5;
      for (const auto& a : actions)
        result.actions_static += !removed_object(a) && observable(a, frames - 1, removal);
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
    tracked.push_back(double(r.actions_tracked_at_end) / double(r.actions_static));
    false_end.push_back(r.false_hypotheses_at_end);
    ms.push_back(r.ms_per_step);
    std::cout << "seed " << seed << ": position error single " << 1e3 * mean(r.single_t) << " mm, fused "
              << 1e3 * mean(r.fused_t) << " mm; removed object gone after " << r.frames_to_vanish
              << " frame(s); " << r.id_switches << " id switches; " << r.actions_tracked_at_end << "/"
              << r.actions_static << " static actions tracked, " << r.false_hypotheses_at_end
              << " false hypotheses 5+ frames old at the end" << std::endl;
  }
  const bool all_vanished =
      std::none_of(vanish.begin(), vanish.end(), [](double v) { return std::isnan(v); });
  nlohmann::json j = {{"runs", options.seeds},
                      {"frames", options.frames},
                      {"single_frame_pos_err_mm", 1e3 * mean(all.single_t)},
                      {"fused_pos_err_mm", number_or_null(1e3 * mean(all.fused_t))},
                      {"single_frame_rot_err_deg", mean(all.single_r) * 180.0 / M_PI},
                      {"fused_rot_err_deg", number_or_null(mean(all.fused_r) * 180.0 / M_PI)},
                      {"removed_object_frames_to_vanish",
                       all_vanished ? nlohmann::json(*std::max_element(vanish.begin(), vanish.end()))
                                    : nlohmann::json(nullptr)},
                      {"id_switches", switches},
                      {"static_actions_tracked_at_end", mean(tracked)},
                      {"false_hypotheses_5_frames_old_at_end", mean(false_end)},
                      {"ms_per_step", mean(ms)}};
  std::cout << j.dump() << std::endl;
  return 0;
}

int evaluate_fusion_sequence(const std::string& dir, const FusionEvalOptions&) {
  auto log = log::get("eval");
  require_input(std::filesystem::is_directory(dir), "fusion: " + dir + " is not a directory");
  const std::vector<std::string> files = pcd_files(dir);
  require_input(files.size() >= 2, "fusion: " + dir + " holds " + std::to_string(files.size()) +
                                       " PCD file(s); a sequence needs two or more");
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  const ah::Embodiment embodiment = ah::load_embodiment("armar3");
  const ah::Extractor extractor(hierarchy, embodiment, ah::ExtractionParams{});
  perception::PerceptionPipeline pipeline;
  perception::PerceptionFrame frame;
  hf::Fusion fusion{hf::FusionParams{}};
  ah::Extraction extraction;
  std::vector<ah::Action> actions;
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
    ah::group_actions(extraction, ah::ActionParams{}, actions);
    std::vector<hf::AffordanceSample> samples;
    afford::tools::samples_from_extraction(extraction, ids, 0, samples, &actions);
    std::vector<hf::ActionObservation> observations;
    hf::observations_from_samples(samples, Pose3(), observations);
    const auto stats = fusion.step(f / 30.0, observations, Pose3(), 0);
    // The patches as the fusion paper's own observations (stream 2).
    const std::vector<afford::domain::SurfacePatch> patches(frame.patches.begin(), frame.patches.end());
    const Eigen::Vector3d up =
        frame.primitives.empty() ? Eigen::Vector3d::UnitZ() : frame.primitives.front().up;
    std::vector<hf::ActionObservation> patch_observations;
    hf::observations_from_patches(patches, up, hf::PatchHeuristicParams{}, 3, Pose3(), patch_observations);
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
    std::cout << std::filesystem::path(files[f]).filename().string() << ": " << frame.primitives.size()
              << " primitives, " << observations.size() << " affordance and " << patch_observations.size()
              << " patch observations; " << stats.matched + patch_stats.matched << " matched, "
              << stats.created + patch_stats.created << " new, " << stats.removed + patch_stats.removed
              << " removed; " << fusion.hypotheses().size() << " hypotheses, " << kept
              << " of the previous frame's " << before << " kept" << std::endl;
    per_frame.push_back({{"file", std::filesystem::path(files[f]).filename().string()},
                         {"observations", observations.size() + patch_observations.size()},
                         {"matched", stats.matched + patch_stats.matched},
                         {"created", stats.created + patch_stats.created},
                         {"hypotheses", fusion.hypotheses().size()},
                         {"kept_from_previous", kept}});
  }
  std::size_t first_kept = 0;
  for (const auto& h : fusion.hypotheses())
    first_kept += std::count(first_ids.begin(), first_ids.end(), h.id);
  nlohmann::json j = {{"frames", files.size()},
                      {"hypotheses_first_frame", first_ids.size()},
                      {"first_frame_ids_kept_to_last",
                       first_ids.empty() ? 0.0 : double(first_kept) / double(first_ids.size())},
                      {"pose_jitter_mm_mean", number_or_null(1e3 * mean(jitter_t))},
                      {"pose_jitter_deg_mean", number_or_null(mean(jitter_r) * 180.0 / M_PI)},
                      {"per_frame", per_frame}};
  std::cout << j.dump() << std::endl;
  return 0;
}

}  // namespace afford::eval
