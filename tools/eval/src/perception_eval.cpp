#include "perception_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/common/hash.hpp"
#include "afford/common/log.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/curved_primitives.hpp"
#include "afford/perception/evaluation.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/perception/plane_segmentation.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"

namespace afford::eval {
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
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

struct Tally {
  std::size_t frames = 0, table_frames = 0, tables_found = 0, cylinder_objects = 0, cylinders_found = 0;
  // Curved primitives reported on frames of known object shapes, and those whose majority is an
  // object of their own shape; spurious ones on box-only frames.
  std::size_t shape_frames = 0, box_frames = 0;
  std::size_t cylinders_reported = 0, cylinders_on_cylinders = 0, cylinders_on_boxes = 0;
  std::size_t spheres_reported = 0, spheres_on_boxes = 0;
  std::size_t rings_reported = 0;  // tori (none of the mOSD objects is a ring)
  std::size_t scored_pixels = 0, majority_pixels = 0;
  std::vector<double> purities, coverages, table_errors, milliseconds, primitive_milliseconds,
      cylinder_radius_errors_mm;
  void add(const afford::perception::FrameScore& s, std::uint32_t table, double ms, double primitives_ms) {
    primitive_milliseconds.push_back(primitives_ms);
    ++frames;
    purities.insert(purities.end(), s.purities.begin(), s.purities.end());
    scored_pixels += s.scored_pixels, majority_pixels += s.majority_pixels;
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
  static nlohmann::json share(std::size_t part, std::size_t whole) {
    return whole ? nlohmann::json(double(part) / double(whole)) : nlohmann::json(nullptr);
  }
  nlohmann::json json() const {
    return {{"frames", frames},
            {"frames_with_known_shapes", shape_frames},
            {"box_only_frames", box_frames},
            {"cylinder_precision", share(cylinders_on_cylinders, cylinders_reported)},
            {"cylinders_reported", cylinders_reported},
            {"spurious_cylinders_per_frame", share(cylinders_on_boxes, box_frames)},
            // No mOSD object is a ball: every sphere reported on a frame of known shapes is spurious.
            {"sphere_precision", spheres_reported ? nlohmann::json(0.0) : nlohmann::json(nullptr)},
            {"spheres_reported", spheres_reported},
            {"rings_reported", rings_reported},
            {"spurious_spheres_per_frame", share(spheres_on_boxes, box_frames)},
            {"mean_purity", number_or_null(mean(purities))},
            {"pixel_purity", share(majority_pixels, scored_pixels)},
            {"objects_covered_80", number_or_null(covered_80())},
            {"table_found", table_frames ? nlohmann::json(double(tables_found) / double(table_frames))
                                         : nlohmann::json(nullptr)},
            {"table_normal_err_deg_median", number_or_null(median(table_errors))},
            {"cylinders_found", share(cylinders_found, cylinder_objects)},
            {"cylinder_objects", cylinder_objects},
            {"cylinder_radius_err_mm_median", number_or_null(median(cylinder_radius_errors_mm))},
            {"ms_per_frame_median", number_or_null(median(milliseconds))},
            {"ms_planes_and_curved_median", number_or_null(median(primitive_milliseconds))}};
  }
};

// The whole perception frame (planes, cylinders, spheres, descriptions, surface geometry and
// patches) as the node runs it, in the camera frame.
using Detector = afford::perception::PerceptionPipeline;

// Runs the pipeline on one frame; `ms` is the whole frame, `primitives_ms` planes + curved.
// `rejected` is perception's reason when the frame gave nothing (unorganized, empty, ...).
std::vector<DetectedPrimitive> detect(Detector& pipeline, const afford::cloud::Cloud& cloud, double& ms,
                                      double& primitives_ms, std::string* rejected = nullptr) {
  static afford::perception::PerceptionFrame frame;  // reused across frames
  pipeline.process(cloud, std::nullopt, afford::geometry::Pose3(), frame);
  if (rejected) *rejected = frame.rejected;
  ms = frame.times.total;
  primitives_ms = frame.times.planes + frame.times.curved;
  std::vector<DetectedPrimitive> out;
  for (const auto& p : frame.primitives) {
    DetectedPrimitive d;
    using T = afford::domain::Primitive::Type;
    d.type = p.type == T::Plane      ? DetectedPrimitive::Type::Plane
             : p.type == T::Cylinder ? DetectedPrimitive::Type::Cylinder
             : p.type == T::Sphere   ? DetectedPrimitive::Type::Sphere
                                     : DetectedPrimitive::Type::Torus;
    d.pixels = p.pixels;
    if (p.type == T::Plane) d.normal = p.normal();
    if (p.type == T::Cylinder || p.type == T::Sphere) d.radius = p.parameters.back();
    if (p.type == T::Torus) d.radius = p.parameters[6];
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
    const char* const kinds[] = {"plane", "cylinder", "sphere", "torus"};
    const char* kind = kinds[int(p.type)];
    log->debug("{}: {} of {} px, n = ({:.3f} {:.3f} {:.3f}), r = {:.1f} mm, regions{}", frame, kind,
               p.pixels.size(), p.normal.x(), p.normal.y(), p.normal.z(), p.radius * 1000.0, text);
  }
}

// The majority ground-truth region of a primitive's pixels.
std::uint32_t majority_region(const DetectedPrimitive& p, const std::vector<std::uint32_t>& truth) {
  std::map<std::uint32_t, std::size_t> votes;
  for (auto i : p.pixels) votes[truth[i]]++;
  std::uint32_t best = 0;
  std::size_t most = 0;
  for (const auto& [region, n] : votes) {
    if (n > most) most = n, best = region;
  }
  return best;
}

// With --debug-dir: one PNG per frame showing what the scores count. Green: a ground-truth
// object's pixel inside a primitive whose majority it is (covered); red: an object's pixel
// outside (uncovered); blue: a primitive's pixel of another region (impure); grey: the rest.
void write_debug_image(const std::string& debug_dir, const std::string& frame,
                       const afford::cloud::Cloud& cloud, const std::vector<DetectedPrimitive>& detected,
                       const std::vector<std::uint32_t>& truth) {
  if (debug_dir.empty()) return;
  const int w = int(cloud.points.width), h = int(cloud.points.height);
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int i = 0; i < w * h; ++i) {
    if (std::isfinite(cloud.points[i].z)) image.at<cv::Vec3b>(i / w, i % w) = cv::Vec3b(90, 90, 90);
    if (truth[i] > 1) image.at<cv::Vec3b>(i / w, i % w) = cv::Vec3b(0, 0, 220);
  }
  for (const auto& p : detected) {
    const std::uint32_t majority = majority_region(p, truth);
    for (auto i : p.pixels) {
      cv::Vec3b colour = truth[i] == majority
                             ? (majority > 1 ? cv::Vec3b(0, 200, 0) : cv::Vec3b(140, 140, 140))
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
    if (v.is_null())
      s << "-";
    else
      s << std::fixed << std::setprecision(precision) << v.get<double>();
    return s.str();
  };
  std::cout << std::left << std::setw(13) << name << std::right << std::setw(7) << t.frames << std::setw(9)
            << show(j["mean_purity"], 3) << std::setw(9) << show(j["pixel_purity"], 3) << std::setw(11)
            << show(j["objects_covered_80"], 3) << std::setw(8) << show(j["table_found"], 2) << std::setw(11)
            << show(j["table_normal_err_deg_median"], 2) << std::setw(10) << show(j["cylinders_found"], 2)
            << std::setw(10) << show(j["cylinder_precision"], 2) << std::setw(10)
            << show(j["spurious_cylinders_per_frame"], 2) << std::setw(10)
            << show(j["ms_per_frame_median"], 1) << "\n";
}

void print_header() {
  std::cout << std::left << std::setw(13) << "category" << std::right << std::setw(7) << "frames"
            << std::setw(9) << "purity" << std::setw(9) << "px_pur" << std::setw(11) << "covered80"
            << std::setw(8) << "table" << std::setw(11) << "table_deg" << std::setw(10) << "cylinders"
            << std::setw(10) << "cyl_prec" << std::setw(10) << "cyl/box" << std::setw(10) << "ms"
            << "\n";
}

}  // namespace

std::map<std::string, std::string> read_categories(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path + ": cannot read the categories file");
  std::map<std::string, std::string> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string name, category, extra;
    if (!(fields >> name)) continue;
    if (!(fields >> category) || (fields >> extra)) {
      throw InvalidInput(path + ":" + std::to_string(number) + ": expected 'frame category', got '" + line +
                         "'");
    }
    if (!out.emplace(name, category).second) {
      throw InvalidInput(path + ":" + std::to_string(number) + ": frame '" + name + "' is listed twice");
    }
  }
  return out;
}

ObjectShape category_shape(const std::string& category) {
  if (category == "boxes" || category == "stacked") return ObjectShape::Box;
  if (category == "cylindrical") return ObjectShape::Cylinder;
  return ObjectShape::Unknown;
}

afford::cloud::Cloud unorganized(const afford::cloud::Cloud& in, std::uint64_t seed) {
  afford::cloud::Cloud out;
  out.frame_id = in.frame_id;
  out.stamp_sec = in.stamp_sec;
  out.stamp_nanosec = in.stamp_nanosec;
  out.has_color = in.has_color;
  std::vector<std::uint32_t> kept;
  for (std::uint32_t i = 0; i < in.points.size(); ++i) {
    const auto& p = in.points[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) kept.push_back(i);
  }
  std::uint64_t state = seed;
  const auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  for (std::size_t k = kept.size(); k > 1; --k) std::swap(kept[k - 1], kept[next() % k]);
  out.points.reserve(kept.size());
  for (const std::uint32_t i : kept) out.points.push_back(in.points[i]);  // width = size, height 1
  for (const auto& channel : in.extras) {
    afford::cloud::ExtraChannel c = channel;
    c.values.clear();
    c.values.reserve(kept.size() * channel.count);
    for (const std::uint32_t i : kept) {
      for (std::uint32_t k = 0; k < channel.count; ++k)
        c.values.push_back(channel.values[std::size_t(i) * channel.count + k]);
    }
    out.extras.push_back(std::move(c));
  }
  return out;
}

namespace {

// A labelled frame, organized (an unorganized file is organized here, labels with their points,
// so that perception's pixels and the labels' are the same image; `organize_ms` receives the
// time it takes, which counts as perception's). Throws InvalidInput when it cannot be scored.
afford::cloud::Cloud load_labelled(const std::string& file, const std::string& name,
                                   const PerceptionEvalOptions& options, double& organize_ms) {
  afford::cloud::Cloud cloud = afford::cloud::decode(afford::scene_source::read_cloud_file(file));
  if (options.unorganize_seed && cloud.points.isOrganized()) {
    cloud = unorganized(cloud, *options.unorganize_seed ^ afford::fnv1a64(name.data(), name.size()));
  }
  organize_ms = 0.0;
  if (!cloud.points.isOrganized()) {
    const auto start = std::chrono::steady_clock::now();
    afford::cloud::Cloud organized;
    const auto result = afford::cloud::organize(cloud, organized);
    if (!result.refused.empty())
      throw afford::InvalidInput("unorganized, and cannot be organized: " + result.refused);
    cloud = std::move(organized);
    organize_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  return cloud;
}

// Curved primitives on frames whose objects are all of one shape: a cylinder whose majority is
// an object of a cylindrical frame is right; on a box-only frame (object, table or background
// alike) it is spurious. No object is a ball.
void tally_curved(const std::vector<DetectedPrimitive>& detected, const std::vector<std::uint32_t>& truth,
                  ObjectShape shape, std::size_t min_pixels, std::initializer_list<Tally*> tallies) {
  for (Tally* t : tallies) {
    ++t->shape_frames;
    t->box_frames += shape == ObjectShape::Box;
  }
  for (const auto& p : detected) {
    if (p.type == DetectedPrimitive::Type::Plane || p.pixels.size() < min_pixels) continue;
    const std::uint32_t region = majority_region(p, truth);
    for (Tally* t : tallies) {
      if (p.type == DetectedPrimitive::Type::Torus) {
        ++t->rings_reported;
      } else if (p.type == DetectedPrimitive::Type::Cylinder) {
        ++t->cylinders_reported;
        t->cylinders_on_cylinders += shape == ObjectShape::Cylinder && region > 1;
        t->cylinders_on_boxes += shape == ObjectShape::Box;
      } else {
        ++t->spheres_reported;
        t->spheres_on_boxes += shape == ObjectShape::Box;
      }
    }
  }
}

// Cylindrical frames: each object is a cylinder. Found when a cylinder primitive's majority is
// the object; its radius is compared with a cylinder fitted to the object's labelled points.
void tally_cylinder_objects(const std::string& name, const afford::cloud::Cloud& cloud,
                            const std::vector<std::uint32_t>& truth,
                            const afford::perception::FrameScore& score,
                            const std::vector<DetectedPrimitive>& detected,
                            std::initializer_list<Tally*> tallies) {
  auto log = afford::log::get("eval");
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
    for (Tally* t : tallies) t->cylinder_objects++;
    const DetectedPrimitive* match = nullptr;
    for (const auto& p : detected) {
      if (p.type != DetectedPrimitive::Type::Cylinder) continue;
      std::size_t on = 0;
      for (auto i : p.pixels) on += truth[i] == region;
      if (2 * on > p.pixels.size() && (match == nullptr || p.pixels.size() > match->pixels.size()))
        match = &p;
    }
    if (match == nullptr) continue;
    for (Tally* t : tallies) {
      t->cylinders_found++;
      t->cylinder_radius_errors_mm.push_back(std::abs(match->radius - reference.radius) * 1000.0);
    }
    log->debug("{}: object {} reference radius {:.1f} mm, detected {:.1f} mm", name, region,
               reference.radius * 1000.0, match->radius * 1000.0);
  }
}

// The per-category table: the mOSD learn split's categories first, then any other, then all.
void print_table(std::map<std::string, Tally>& by_category, const Tally& all) {
  print_header();
  std::set<std::string> printed;
  for (const char* c : {"boxes", "stacked", "occluded", "cylindrical"}) {
    if (by_category.count(c)) print_row(c, by_category[c]), printed.insert(c);
  }
  for (const auto& [c, t] : by_category) {
    if (!printed.count(c)) print_row(c, t);
  }
  print_row("all", all);
}

}  // namespace

nlohmann::json evaluate_perception_files(const std::vector<std::string>& files,
                                         const PerceptionEvalOptions& options) {
  auto log = afford::log::get("eval");
  const std::map<std::string, std::string> categories = options.categories_file.empty()
                                                            ? std::map<std::string, std::string>{}
                                                            : read_categories(options.categories_file);
  if (!options.debug_dir.empty()) std::filesystem::create_directories(options.debug_dir);
  Detector segmenter;
  std::map<std::string, Tally> by_category;
  Tally all;
  nlohmann::json rejected = nlohmann::json::array();
  std::size_t done = 0, uncategorised = 0;
  const auto reject = [&](const std::string& file, const std::string& why) {
    log->warn("{}: not scored: {}", file, why);
    rejected.push_back({{"file", file}, {"reason", why}});
  };
  for (const auto& file : files) {
    const std::string name = std::filesystem::path(file).stem().string();
    afford::cloud::Cloud cloud;
    std::vector<std::uint32_t> truth;
    double organize_ms = 0.0;
    try {
      cloud = load_labelled(file, name, options, organize_ms);
      truth = afford::perception::mosd_regions(cloud);
    } catch (const afford::InvalidInput& e) {
      reject(file, e.what());
      continue;
    }
    double ms = 0, primitives_ms = 0;
    std::string why;
    const auto detected = detect(segmenter, cloud, ms, primitives_ms, &why);
    ms += organize_ms;
    if (!why.empty()) {
      reject(file, "perception rejected it: " + why);
      continue;
    }
    const auto score = afford::perception::score_frame(cloud, truth, detected, 1);
    log_primitives(name, detected, truth);
    write_debug_image(options.debug_dir, name, cloud, detected, truth);
    const auto listed = categories.find(name);
    const std::string category = listed == categories.end() ? "uncategorised" : listed->second;
    uncategorised += listed == categories.end();
    const ObjectShape shape = category_shape(category);
    for (const auto& [region, c] : score.coverage) {
      if (c < 0.8) log->debug("{}: region {} covered {:.2f}", name, region, c);
    }
    Tally& mine = by_category[category];
    if (shape != ObjectShape::Unknown)
      tally_curved(detected, truth, shape, options.min_curved_pixels, {&mine, &all});
    if (shape == ObjectShape::Cylinder)
      tally_cylinder_objects(name, cloud, truth, score, detected, {&mine, &all});
    mine.add(score, 1, ms, primitives_ms);
    all.add(score, 1, ms, primitives_ms);
    if (++done % 10 == 0) log->info("{} / {} frames", done, files.size());
  }
  if (uncategorised > 0) {
    log->warn(
        "{} of {} frames scored are not in {}: they count in every figure but the shape ones "
        "(cylinders_found, "
        "cylinder_precision, spurious_*)",
        uncategorised, all.frames,
        options.categories_file.empty() ? "a categories file (none given)" : options.categories_file);
  }
  print_table(by_category, all);
  nlohmann::json out = all.json();
  out["frames_rejected"] = rejected.size();
  out["rejected"] = rejected;
  out["frames_uncategorised"] = uncategorised;
  return out;
}

int evaluate_perception_mosd(const std::string& dir, const PerceptionEvalOptions& options) {
  const auto files = afford::scene_source::list_directory_frames(dir);
  if (files.empty()) throw afford::InvalidInput(dir + ": no PCD files");
  const nlohmann::json out = evaluate_perception_files(files, options);
  std::cout << out.dump() << std::endl;
  return out["frames"].get<std::size_t>() > 0 ? 0 : 3;
}

int evaluate_perception_synthetic(const PerceptionEvalOptions& options) {
  if (!options.debug_dir.empty()) std::filesystem::create_directories(options.debug_dir);
  Detector segmenter;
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
    // The table and clutter scenes' table is the top face of object 2 (label 24).
    const std::uint32_t table = name == "table" || name == "clutter" ? 24 : 0;
    double ms = 0, primitives_ms = 0;
    const auto detected = detect(segmenter, cloud, ms, primitives_ms);
    Tally one;
    const auto score = afford::perception::score_frame(cloud, truth, detected, table);
    log_primitives(name, detected, truth);
    write_debug_image(options.debug_dir, name, cloud, detected, truth);
    one.add(score, table, ms, primitives_ms);
    all.add(score, table, ms, primitives_ms);
    print_row(name, one);
  }
  print_row("all", all);
  std::cout << all.json().dump() << std::endl;
  return 0;
}

}  // namespace afford::eval
