// afford_eval: measures components against ground truth: `afford_eval perception` and
// `afford_eval affordances` (affordance_eval.cpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/curved_primitives.hpp"
#include "afford/perception/evaluation.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/perception/plane_segmentation.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "affordance_eval.hpp"
#include "demonstration_eval.hpp"
#include "planning_eval.hpp"
#include "fusion_eval.hpp"

namespace {

using afford::perception::DetectedPrimitive;

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

struct Tally {
  std::size_t frames = 0, table_frames = 0, tables_found = 0, cylinder_objects = 0, cylinders_found = 0;
  std::vector<double> purities, coverages, table_errors, milliseconds, primitive_milliseconds,
      cylinder_radius_errors_mm;
  void add(const afford::perception::FrameScore& s, std::uint32_t table, double ms, double primitives_ms) {
    primitive_milliseconds.push_back(primitives_ms);
    ++frames;
    purities.insert(purities.end(), s.purities.begin(), s.purities.end());
    for (const auto& [region, c] : s.coverage) {
      if (region != table) coverages.push_back(c);
    }
    if (table != 0) {
      ++table_frames;
      tables_found += s.table_found;
      if (s.table_normal_error_deg) table_errors.push_back(*s.table_normal_error_deg);
    }
    milliseconds.push_back(ms);
  }
  double covered_80() const {
    if (coverages.empty()) return std::nan("");
    return double(std::count_if(coverages.begin(), coverages.end(), [](double c) { return c >= 0.8; })) /
           double(coverages.size());
  }
  nlohmann::json json() const {
    return {{"frames", frames},
            {"mean_purity", number_or_null(mean(purities))},
            {"objects_covered_80", number_or_null(covered_80())},
            {"table_found", table_frames ? nlohmann::json(double(tables_found) / double(table_frames)) : nlohmann::json(nullptr)},
            {"table_normal_err_deg_median", number_or_null(median(table_errors))},
            {"cylinders_found", cylinder_objects ? nlohmann::json(double(cylinders_found) / double(cylinder_objects)) : nlohmann::json(nullptr)},
            {"cylinder_radius_err_mm_median", number_or_null(median(cylinder_radius_errors_mm))},
            {"ms_per_frame_median", number_or_null(median(milliseconds))},
            {"ms_planes_and_curved_median", number_or_null(median(primitive_milliseconds))}};
  }
};

// The whole perception frame (planes, cylinders, spheres, descriptions, surface geometry and
// patches) as the node runs it, in the camera frame.
using Detector = afford::perception::PerceptionPipeline;

// Runs the pipeline on one frame; `ms` is the whole frame, `primitives_ms` planes + curved.
std::vector<DetectedPrimitive> detect(Detector& pipeline, const afford::cloud::Cloud& cloud, double& ms,
                                      double& primitives_ms) {
  static afford::perception::PerceptionFrame frame;  // reused across frames
  pipeline.process(cloud, std::nullopt, afford::geometry::Pose3(), frame);
  ms = frame.times.total;
  primitives_ms = frame.times.planes + frame.times.curved;
  std::vector<DetectedPrimitive> out;
  for (const auto& p : frame.primitives) {
    DetectedPrimitive d;
    using T = afford::perception::Primitive::Type;
    d.type = p.type == T::Plane ? DetectedPrimitive::Type::Plane
             : p.type == T::Cylinder ? DetectedPrimitive::Type::Cylinder : DetectedPrimitive::Type::Sphere;
    d.pixels = p.pixels;
    if (p.type == T::Plane) d.normal = p.normal();
    if (p.type != T::Plane) d.radius = p.parameters.back();
    out.push_back(std::move(d));
  }
  return out;
}

// At debug level: every primitive with the ground-truth regions holding >= 5 % of it.
void log_primitives(const std::string& frame, const std::vector<DetectedPrimitive>& detected,
                    const std::vector<std::uint32_t>& truth) {
  auto log = afford::log::get("eval");
  if (!log->should_log(spdlog::level::debug)) return;
  for (const auto& p : detected) {
    std::map<std::uint32_t, std::size_t> votes;
    for (auto i : p.pixels) votes[truth[i]]++;
    std::string text;
    for (const auto& [l, c] : votes) {
      if (c * 20 >= p.pixels.size()) text += " " + std::to_string(l) + ":" + std::to_string(c);
    }
    const char* kind = p.type == DetectedPrimitive::Type::Plane ? "plane" : p.type == DetectedPrimitive::Type::Cylinder ? "cylinder" : "sphere";
    log->debug("{}: {} of {} px, n = ({:.3f} {:.3f} {:.3f}), r = {:.1f} mm, regions{}", frame, kind, p.pixels.size(),
               p.normal.x(), p.normal.y(), p.normal.z(), p.radius * 1000.0, text);
  }
}

// With --debug-dir: one PNG per frame showing what the scores count. Green: a ground-truth
// object's pixel inside a primitive whose majority it is (covered); red: an object's pixel
// outside (uncovered); blue: a primitive's pixel of another region (impure); grey: the rest.
std::string debug_dir;
void write_debug_image(const std::string& frame, const afford::cloud::Cloud& cloud,
                       const std::vector<DetectedPrimitive>& detected, const std::vector<std::uint32_t>& truth) {
  if (debug_dir.empty()) return;
  const int w = int(cloud.points.width), h = int(cloud.points.height);
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int i = 0; i < w * h; ++i) {
    if (std::isfinite(cloud.points[i].z)) image.at<cv::Vec3b>(i / w, i % w) = cv::Vec3b(90, 90, 90);
    if (truth[i] > 1) image.at<cv::Vec3b>(i / w, i % w) = cv::Vec3b(0, 0, 220);
  }
  for (const auto& p : detected) {
    std::map<std::uint32_t, std::size_t> votes;
    for (auto i : p.pixels) votes[truth[i]]++;
    std::uint32_t majority = 0;
    std::size_t best = 0;
    for (const auto& [l, c] : votes) {
      if (c > best) best = c, majority = l;
    }
    for (auto i : p.pixels) {
      cv::Vec3b colour = truth[i] == majority ? (majority > 1 ? cv::Vec3b(0, 200, 0) : cv::Vec3b(140, 140, 140))
                                              : cv::Vec3b(220, 80, 0);
      image.at<cv::Vec3b>(int(i) / w, int(i) % w) = colour;
    }
  }
  const std::string path = (std::filesystem::path(debug_dir) / (frame + ".png")).string();
  if (!cv::imwrite(path, image)) throw afford::InvalidInput(path + ": cannot write PNG");
}

void print_row(const std::string& name, const Tally& t) {
  const auto j = t.json();
  auto show = [](const nlohmann::json& v, int precision) {
    std::ostringstream s;
    if (v.is_null()) s << "-";
    else s << std::fixed << std::setprecision(precision) << v.get<double>();
    return s.str();
  };
  std::cout << std::left << std::setw(13) << name << std::right << std::setw(7) << t.frames << std::setw(9)
            << show(j["mean_purity"], 3) << std::setw(11) << show(j["objects_covered_80"], 3) << std::setw(8)
            << show(j["table_found"], 2) << std::setw(11) << show(j["table_normal_err_deg_median"], 2)
            << std::setw(10) << show(j["cylinders_found"], 2) << std::setw(10) << show(j["ms_per_frame_median"], 1)
            << "\n";
}

void print_header() {
  std::cout << std::left << std::setw(13) << "category" << std::right << std::setw(7) << "frames" << std::setw(9)
            << "purity" << std::setw(11) << "covered80" << std::setw(8) << "table" << std::setw(11) << "table_deg"
            << std::setw(10) << "cylinders" << std::setw(10) << "ms" << "\n";
}

int evaluate_mosd(const std::string& dir, Detector& segmenter) {
  auto log = afford::log::get("eval");
  const auto files = afford::scene_source::list_directory_frames(dir);
  if (files.empty()) throw afford::InvalidInput(dir + ": no PCD files");
  std::map<std::string, Tally> by_category;
  Tally all;
  std::size_t done = 0;
  for (const auto& file : files) {
    afford::cloud::Cloud cloud;
    try {
      cloud = afford::cloud::decode(afford::scene_source::read_cloud_file(file));
    } catch (const afford::InvalidInput& e) {
      log->error("{}", e.what());
      continue;
    }
    const auto truth = afford::perception::mosd_regions(cloud);
    double ms = 0, primitives_ms = 0;
    const auto detected = detect(segmenter, cloud, ms, primitives_ms);
    const auto score = afford::perception::score_frame(cloud, truth, detected, 1);
    std::smatch m;
    const std::string name = std::filesystem::path(file).stem().string();
    log_primitives(name, detected, truth);
    write_debug_image(name, cloud, detected, truth);
    const int number = std::regex_search(name, m, std::regex("(\\d+)$")) ? std::stoi(m[1]) : 0;
    const std::string category = afford::perception::mosd_category(number);
    for (const auto& [region, c] : score.coverage) {
      if (c < 0.8) log->debug("{}: region {} covered {:.2f}", name, region, c);
    }
    // Cylindrical frames: each object is a cylinder. Found when a cylinder primitive's majority
    // is the object; its radius is compared with a cylinder fitted to the object's labelled points.
    if (category == "cylindrical") {
      for (const auto& [region, c] : score.coverage) {
        if (region == 1) continue;
        std::vector<std::uint32_t> object_pixels;
        for (std::uint32_t i = 0; i < truth.size(); ++i) {
          if (truth[i] == region && std::isfinite(cloud.points[i].z)) object_pixels.push_back(i);
        }
        afford::perception::CurvedPrimitive reference;
        // The reference sees (nearly) every labelled point and searches longer than the detector.
        afford::perception::CurvedPrimitiveParams reference_params;
        reference_params.max_sample_points = 5000;
        reference_params.max_iterations = 500;
        if (!afford::perception::fit_cylinder(cloud, object_pixels, reference_params, reference)) {
          log->warn("{}: no reference cylinder fits object {}", name, region);
          continue;
        }
        for (Tally* t : {&by_category[category], &all}) t->cylinder_objects++;
        const DetectedPrimitive* match = nullptr;
        for (const auto& p : detected) {
          if (p.type != DetectedPrimitive::Type::Cylinder) continue;
          std::size_t on = 0;
          for (auto i : p.pixels) on += truth[i] == region;
          if (2 * on > p.pixels.size() && (match == nullptr || p.pixels.size() > match->pixels.size())) match = &p;
        }
        if (match == nullptr) continue;
        for (Tally* t : {&by_category[category], &all}) {
          t->cylinders_found++;
          t->cylinder_radius_errors_mm.push_back(std::abs(match->radius - reference.radius) * 1000.0);
        }
        log->debug("{}: object {} reference radius {:.1f} mm, detected {:.1f} mm", name, region,
                   reference.radius * 1000.0, match->radius * 1000.0);
      }
    }
    by_category[category].add(score, 1, ms, primitives_ms);
    all.add(score, 1, ms, primitives_ms);
    if (++done % 10 == 0) log->info("{} / {} frames", done, files.size());
  }
  print_header();
  for (const char* c : {"boxes", "stacked", "occluded", "cylindrical"}) {
    if (by_category.count(c)) print_row(c, by_category[c]);
  }
  print_row("all", all);
  std::cout << all.json().dump() << std::endl;
  return 0;
}

int evaluate_synthetic(Detector& segmenter) {
  Tally all;
  print_header();
  for (const auto& name : afford::scene_source::scene_names()) {
    afford::scene_source::SceneSourceParams params;
    params.scene = name;
    afford::scene_source::FrameSource source(params);
    const auto cloud = afford::cloud::decode(source.frame(0).cloud);
    // Regions are the labels themselves (object and part): each face, side or cap is one surface.
    std::vector<std::uint32_t> truth(cloud.points.size());
    const auto* label = cloud.find_extra("label");
    for (std::size_t i = 0; i < truth.size(); ++i) truth[i] = static_cast<std::uint32_t>(label->values[i]);
    // The table scene's table is the top face of object 2 (label 24).
    const std::uint32_t table = name == "table" ? 24 : 0;
    double ms = 0, primitives_ms = 0;
    const auto detected = detect(segmenter, cloud, ms, primitives_ms);
    Tally one;
    const auto score = afford::perception::score_frame(cloud, truth, detected, table);
    log_primitives(name, detected, truth);
    write_debug_image(name, cloud, detected, truth);
    one.add(score, table, ms, primitives_ms);
    all.add(score, table, ms, primitives_ms);
    print_row(name, one);
  }
  print_row("all", all);
  std::cout << all.json().dump() << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"afford_eval: measures afford's components against ground truth."};
  app.require_subcommand(1);
  auto* perception = app.add_subcommand(
      "perception",
      "primitives against labelled frames: per-category table, then one JSON line (frames, mean_purity, "
      "objects_covered_80, table_found, table_normal_err_deg_median, cylinders_found, "
      "cylinder_radius_err_mm_median, ms_per_frame_median)");
  std::string mosd_dir;
  bool synthetic = false;
  std::string log_level = "info";
  perception->add_option("--mosd", mosd_dir, "directory of mOSD-format labelled PCDs (label decades = objects, 1-9 = table)");
  perception->add_flag("--synthetic", synthetic, "the built-in synthetic scenes against their ground truth");
  perception->add_option("--debug-dir", debug_dir,
                         "write a PNG per frame here: green covered, red uncovered object pixels, blue impure");
  auto* affordances = app.add_subcommand(
      "affordances",
      "the affordance hierarchy on perceived primitives: --synthetic prints per-label precision and recall, "
      "--mosd support on the table and grasps on the objects that fit the hand; then one JSON line (precision, "
      "recall or support_on_table, graspable_objects_with_grasp; ms_per_frame_median)");
  std::string affordance_mosd;
  bool affordance_synthetic = false;
  afford::eval::AffordanceEvalOptions affordance_options;
  affordances->add_option("--mosd", affordance_mosd, "directory of mOSD-format labelled PCDs");
  affordances->add_flag("--synthetic", affordance_synthetic, "the built-in scenes against their expected affordances");
  affordances->add_option("--embodiment", affordance_options.embodiment, "human, armar3, armar4 or a YAML file");
  affordances->add_option("--threshold", affordance_options.threshold, "score poses with certainty >= this");
  auto* fusion = app.add_subcommand(
      "fusion",
      "hypothesis fusion: --synthetic a simulated moving-camera sequence with known action poses, sensor noise, "
      "dropouts, clutter and an object removed half way; --sequence DIR consecutive PCD frames through perception, "
      "the hierarchy and the patch heuristics; then one JSON line (single_frame_pos_err_mm, fused_pos_err_mm, "
      "single_frame_rot_err_deg, fused_rot_err_deg, removed_object_frames_to_vanish, id_switches; or ids kept and "
      "pose jitter)");
  bool fusion_synthetic = false;
  std::string fusion_sequence;
  afford::eval::FusionEvalOptions fusion_options;
  fusion->add_flag("--synthetic", fusion_synthetic, "the built-in simulated sequence against its ground truth");
  fusion->add_option("--sequence", fusion_sequence, "a directory of consecutive organized PCD frames (e.g. grabber_sequences/pcd)");
  fusion->add_option("--seeds", fusion_options.seeds, "synthetic: runs averaged (default 10)");
  fusion->add_option("--frames", fusion_options.frames, "synthetic: frames per run (default 40)");
  fusion->fallthrough();
  auto* planning = app.add_subcommand(
      "planning",
      "reach planning: --scenarios runs the built-in scenarios (valve turn, ladder rung, box lift, wall lean, "
      "handrail) x frames x start configurations through perception, the hierarchy, reachability, selection and the "
      "reach planner, and re-checks every plan densely (1 cm / 1 deg)");
  bool planning_scenarios = false;
  afford::eval::PlanningEvalOptions planning_options;
  planning->add_flag("--scenarios", planning_scenarios, "the built-in scenarios")->required();
  planning->add_option("--maps", planning_options.maps_dir, "directory of left_hand.map and right_hand.map (build/maps)");
  planning->add_option("--seeds", planning_options.seeds, "frames per scenario, also the IK seeds (default 3)");
  planning->add_option("--starts", planning_options.starts, "start configurations, 1-4 (default 3)");
  planning->add_option("--planner", planning_options.planner, "OMPL planner (default RRTConnect)");
  planning->add_option("--planning-time", planning_options.planning_time, "budget per plan [s] (default 1)");
  planning->add_option("--only", planning_options.only, "one scenario by name");
  planning->add_option("--base-pose", planning_options.base_pose, "X_WB x y z qx qy qz qw for the scenarios run")->expected(7);
  planning->add_option("--frames", planning_options.frames, "frames pooled per run, as fusion would (default 5)");
  planning->fallthrough();

  auto* demonstration = app.add_subcommand(
      "demonstration",
      "grasp affordances from demonstration: --synthetic trains on demonstrated objects of the synthetic grasping world "
      "(three families, planted shared affordances), proposes 6 grasps per novel object, judges them with the grasp "
      "oracle beside the paper's naive model; then one JSON line (ari, learned_success, naive_success, "
      "heldout_loglik, baseline_loglik)");
  bool demonstration_synthetic = false;
  afford::eval::DemonstrationEvalOptions demonstration_options;
  demonstration->add_flag("--synthetic", demonstration_synthetic, "the synthetic grasping world")->required();
  demonstration->add_option("--seeds", demonstration_options.seeds, "worlds averaged (default 5)");
  demonstration->fallthrough();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  app.fallthrough();
  perception->fallthrough();
  affordances->fallthrough();
  CLI11_PARSE(app, argc, argv);
  auto log = afford::log::get("eval");
  try {
    afford::log::set_level(log_level);
    if (planning->parsed()) return afford::eval::evaluate_planning_scenarios(planning_options);
    if (demonstration->parsed()) return afford::eval::evaluate_demonstration_synthetic(demonstration_options);
    if (fusion->parsed()) {
      if (fusion_sequence.empty() == !fusion_synthetic) {
        throw afford::InvalidInput("fusion: give exactly one of --synthetic or --sequence DIR");
      }
      return fusion_synthetic ? afford::eval::evaluate_fusion_synthetic(fusion_options)
                              : afford::eval::evaluate_fusion_sequence(fusion_sequence, fusion_options);
    }
    if (affordances->parsed()) {
      if (affordance_mosd.empty() == !affordance_synthetic) {
        throw afford::InvalidInput("affordances: give exactly one of --mosd DIR or --synthetic");
      }
      return affordance_synthetic ? afford::eval::evaluate_affordances_synthetic(affordance_options)
                                  : afford::eval::evaluate_affordances_mosd(affordance_mosd, affordance_options);
    }
    if (mosd_dir.empty() == !synthetic) throw afford::InvalidInput("perception: give exactly one of --mosd DIR or --synthetic");
    if (!debug_dir.empty()) std::filesystem::create_directories(debug_dir);
    Detector segmenter;
    return synthetic ? evaluate_synthetic(segmenter) : evaluate_mosd(mosd_dir, segmenter);
  } catch (const afford::InvalidInput& e) {
    log->error("{}", e.what());
    return 2;
  }
}
