#include "afford/reachability/map_builder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <thread>

#include "afford/common/error.hpp"

namespace afford::reachability {
namespace {

// A seeded stream with outputs fixed by the standard (mt19937_64's sequence is specified;
// std::uniform_real_distribution's is not).
class Random {
 public:
  Random(std::uint64_t seed, std::uint64_t stream) {
    std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                      static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
    engine_.seed(seq);
  }
  double uniform(double low, double high) { return low + (high - low) * ((engine_() >> 11) * 0x1.0p-53); }

 private:
  std::mt19937_64 engine_;
};

// Corners of a link's shapes in frame F (boxes exactly, cylinders and spheres by their bounding box).
std::vector<Point2> footprint(const robot::Link& link, const Eigen::Isometry3d& X_FL) {
  std::vector<Point2> points;
  for (const auto& shape : link.shapes) {
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
    switch (shape.type) {
      case robot::CollisionShape::Type::Box:
        half = 0.5 * shape.dimensions;
        break;
      case robot::CollisionShape::Type::Cylinder:
        half = Eigen::Vector3d(shape.dimensions.x(), shape.dimensions.x(), 0.5 * shape.dimensions.y());
        break;
      case robot::CollisionShape::Type::Sphere:
        half = Eigen::Vector3d::Constant(shape.dimensions.x());
        break;
    }
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d c((corner & 1 ? 1 : -1) * half.x(), (corner & 2 ? 1 : -1) * half.y(),
                              (corner & 4 ? 1 : -1) * half.z());
      const Eigen::Vector3d p = X_FL * (shape.X_LS * c);
      points.emplace_back(p.x(), p.y());
    }
  }
  return points;
}

}  // namespace

const char* to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::Valid:
      return "valid";
    case Verdict::OutOfLimits:
      return "out of joint limits";
    case Verdict::SelfCollision:
      return "self-collision";
    case Verdict::Ground:
      return "below the ground";
    case Verdict::Unstable:
      return "statically unstable";
  }
  return "?";
}

MapBuilder::MapBuilder(std::shared_ptr<const robot::RobotModel> model, MapBuildParams params)
    : model_(std::move(model)), params_(std::move(params)) {
  AFFORD_DEMAND(model_ != nullptr);
  const robot::RobotModel& m = *model_;
  const std::string ee = "end effector '" + params_.end_effector + "'";
  tip_ = m.link_index(params_.tip_link, ee);
  left_sole_ = m.link_index(params_.stance.left_sole, "the left sole");
  right_sole_ = m.link_index(params_.stance.right_sole, "the right sole");
  left_foot_ = m.link_index(params_.stance.left_foot, "the left foot");
  right_foot_ = m.link_index(params_.stance.right_foot, "the right foot");
  require_input(
      params_.support == "both_feet" || params_.support == "left_foot" || params_.support == "right_foot",
      "map parameters: support must be both_feet, left_foot or right_foot, got '" + params_.support + "'");
  require_input(params_.samples > 0 && params_.upper_body_per_pelvis > 0 && params_.chunk_samples > 0 &&
                    params_.chunk_samples % params_.upper_body_per_pelvis == 0,
                "map parameters: samples, upper_body_per_pelvis and chunk_samples must be positive, and "
                "chunk_samples a multiple of upper_body_per_pelvis");

  // B from the neutral configuration: soles flat, B on the ground midway between them.
  robot::LinkPoses X_RL;
  m.forward_kinematics(m.neutral_configuration(), X_RL);
  for (int sole : {left_sole_, right_sole_})
    require_input(X_RL[sole].linear().col(2).dot(-Eigen::Vector3d::UnitZ()) > 0.999,
                  "robot '" + m.name() + "': sole frame '" + m.links()[sole].name +
                      "' must have z pointing down (into the ground) at the neutral configuration");
  const Eigen::Vector3d mid = 0.5 * (X_RL[left_sole_].translation() + X_RL[right_sole_].translation());
  X_BR0_ = Eigen::Translation3d(-mid);
  X_B_left_sole_ = X_BR0_ * X_RL[left_sole_];
  X_B_right_sole_ = X_BR0_ * X_RL[right_sole_];

  std::vector<Point2> points;
  const auto add_foot = [&](int foot) {
    const auto p = footprint(m.links()[foot], X_BR0_ * X_RL[foot]);
    points.insert(points.end(), p.begin(), p.end());
  };
  if (params_.support != "right_foot") {
    add_foot(left_foot_);
    support_legs_.push_back(left_sole_);
    ground_excluded_.push_back(left_foot_);
  }
  if (params_.support != "left_foot") {
    add_foot(right_foot_);
    support_legs_.push_back(right_sole_);
    ground_excluded_.push_back(right_foot_);
  }
  polygon_ = SupportPolygon::hull(points);

  // Joints of the supporting legs follow by IK; all others are drawn.
  std::vector<bool> on_support_leg(m.num_joints(), false);
  for (int sole : support_legs_) {
    robot::KinematicChain chain(model_, m.links()[0].name, m.links()[sole].name);
    for (int j : chain.joint_indices()) on_support_leg[j] = true;
  }
  for (std::size_t j = 0; j < m.num_joints(); ++j)
    if (!on_support_leg[j]) free_joints_.push_back(static_cast<int>(j));
}

MapBuilder::~MapBuilder() = default;

Evaluation MapBuilder::evaluate(const Eigen::VectorXd& q, const Eigen::Isometry3d& X_BR) const {
  thread_local robot::LinkPoses X_RL, X_BL;
  Evaluation out;
  if (!model_->within_limits(q)) {
    out.verdict = Verdict::OutOfLimits;
    return out;
  }
  model_->forward_kinematics(q, X_RL);
  if (model_->in_self_collision(X_RL)) {
    out.verdict = Verdict::SelfCollision;
    return out;
  }
  X_BL.resize(X_RL.size());
  for (std::size_t i = 0; i < X_RL.size(); ++i) X_BL[i] = X_BR * X_RL[i];
  if (model_->lowest_point(X_BL, ground_excluded_) < -params_.ground_tolerance) {
    out.verdict = Verdict::Ground;
    return out;
  }
  out.p_BCm = model_->center_of_mass(X_BL);
  // Eq. 10: the ground projection; eq. 9 over the support polygon.
  const Point2 com_xy = out.p_BCm.head<2>();
  if (!polygon_.contains(com_xy)) {
    out.verdict = Verdict::Unstable;
    return out;
  }
  out.stability = stability(polygon_, com_xy);
  out.X_BE = X_BL[tip_];
  return out;
}

// One thread's state: its solvers and its private grids, merged by maximum at the end.
struct MapBuilder::Worker {
  Worker(const MapBuilder& builder, std::size_t cells)
      : tip_chain(builder.model_, builder.model_->links()[0].name,
                  builder.model_->links()[builder.tip_].name),
        stability(cells, 0),
        manipulability(cells, 0) {}
  robot::KinematicChain tip_chain;
  std::vector<std::uint8_t> stability, manipulability;
  BuildProgress counts;
};

namespace {
// Leg seeds: the middle of each joint's range (knees bent), which converges for the pelvis poses
// drawn; later draws of a chunk start from the chunk's previous solution.
Eigen::VectorXd mid_range(const robot::RobotModel& m) {
  Eigen::VectorXd q(m.num_joints());
  for (std::size_t j = 0; j < m.num_joints(); ++j) q[j] = 0.5 * (m.joints()[j].lower + m.joints()[j].upper);
  return q;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> MapBuilder::leg_chains() const {
  std::vector<std::pair<std::string, std::string>> chains;
  for (int sole : support_legs_) chains.emplace_back(model_->links()[0].name, model_->links()[sole].name);
  return chains;
}

MapHeader MapBuilder::new_header() const {
  MapHeader h;
  h.robot_name = model_->name();
  h.robot_hash = model_->description_hash();
  h.end_effector = params_.end_effector;
  h.tip_link = params_.tip_link;
  h.support = params_.support;
  h.position_resolution = params_.position_resolution;
  h.orientation_resolution = params_.orientation_resolution;
  h.seed = params_.seed;
  return h;
}

namespace {
// Draws and evaluates the samples of chunk `chunk`, calling `use` for every valid one.
template <class Use>
void run_chunk(const MapBuilder& builder, const std::vector<int>& free_joints,
               const std::vector<std::pair<std::string, std::string>>& leg_chains,
               const std::vector<Eigen::Isometry3d>& sole_targets, std::uint64_t seed, std::uint64_t stream,
               int samples, int per_pelvis, BuildProgress& counts, Use&& use) {
  const robot::RobotModel& m = builder.model();
  const PelvisSampling& ps = builder.params().pelvis;
  Random random(seed, stream);
  // Fresh solvers per chunk: KDL's solver keeps state between calls, and a chunk must not depend
  // on which chunks its thread ran before (the map would depend on the thread count).
  std::vector<robot::KinematicChain> legs;
  for (const auto& [base, tip] : leg_chains) legs.emplace_back(builder.model_ptr(), base, tip);
  Eigen::VectorXd q = mid_range(m);
  const Eigen::VectorXd seed_q = q;
  const Point2 center = builder.support_polygon().center();
  const double height = builder.reference_pelvis_pose().translation().z();
  for (int drawn = 0; drawn < samples; drawn += per_pelvis) {
    Eigen::Isometry3d X_BR = Eigen::Isometry3d::Identity();
    X_BR.translation() = Eigen::Vector3d(center.x() + random.uniform(-ps.x_range, ps.x_range),
                                         center.y() + random.uniform(-ps.y_range, ps.y_range),
                                         height + random.uniform(-ps.lowest, ps.highest));
    X_BR.linear() =
        rotation_from_rpy(random.uniform(-ps.roll, ps.roll), random.uniform(-ps.pitch_back, ps.pitch_forward),
                          random.uniform(-ps.yaw, ps.yaw));
    bool legs_ok = true;
    for (std::size_t k = 0; k < legs.size() && legs_ok; ++k) {
      const Eigen::Isometry3d X_R_sole = X_BR.inverse() * sole_targets[k];
      if (!legs[k].inverse_kinematics(X_R_sole, q)) {
        // Retry once from the fixed seed: the previous solution may be on the far side.
        for (int j : legs[k].joint_indices()) q[j] = seed_q[j];
        legs_ok = legs[k].inverse_kinematics(X_R_sole, q);
      }
    }
    counts.samples += per_pelvis;
    if (!legs_ok) {
      counts.ik_failed += per_pelvis;
      for (std::size_t k = 0; k < legs.size(); ++k)
        for (int j : legs[k].joint_indices()) q[j] = seed_q[j];
      continue;
    }
    for (int u = 0; u < per_pelvis; ++u) {
      for (int j : free_joints) q[j] = random.uniform(m.joints()[j].lower, m.joints()[j].upper);
      const Evaluation e = builder.evaluate(q, X_BR);
      switch (e.verdict) {
        case Verdict::Valid:
          use(q, e);
          break;
        case Verdict::SelfCollision:
          ++counts.self_collision;
          break;
        case Verdict::Ground:
          ++counts.ground;
          break;
        case Verdict::Unstable:
          ++counts.unstable;
          break;
        case Verdict::OutOfLimits:
          ++counts.ik_failed;
          break;
      }
    }
  }
}

void add(BuildProgress& total, const BuildProgress& part) {
  total.samples += part.samples;
  total.valid += part.valid;
  total.ik_failed += part.ik_failed;
  total.self_collision += part.self_collision;
  total.ground += part.ground;
  total.unstable += part.unstable;
  total.outside_bounds += part.outside_bounds;
}
}  // namespace

StabilityMap MapBuilder::build(const ProgressCallback& progress, const std::atomic<bool>* stop) const {
  // Pre-pass (its own random streams, above any chunk's): bounds and manipulability scale.
  MapHeader header = new_header();
  Worker worker(*this, 0);
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  double best_manipulability = 0.0;
  BuildProgress pre;
  std::vector<Eigen::Isometry3d> soles;
  for (int sole : support_legs_) soles.push_back(sole == left_sole_ ? X_B_left_sole_ : X_B_right_sole_);
  run_chunk(*this, free_joints_, leg_chains(), soles, params_.seed, ~std::uint64_t{0},
            params_.prepass_samples, params_.upper_body_per_pelvis, pre,
            [&](const Eigen::VectorXd& q, const Evaluation& e) {
              low = low.cwiseMin(e.X_BE.translation());
              high = high.cwiseMax(e.X_BE.translation());
              best_manipulability = std::max(best_manipulability, worker.tip_chain.manipulability(q));
            });
  require_input(low.allFinite(), "map for " + params_.end_effector + ": none of " +
                                     std::to_string(params_.prepass_samples) +
                                     " pre-pass configurations was valid; check the pelvis sampling and the "
                                     "support ('" +
                                     params_.support + "')");
  const double r = params_.position_resolution;
  low -= Eigen::Vector3d::Constant(params_.bounds_margin);
  high += Eigen::Vector3d::Constant(params_.bounds_margin);
  low.z() = std::max(low.z(), -params_.ground_tolerance - r);  // nothing valid lies under the ground
  for (int i = 0; i < 3; ++i) {
    header.min[i] = std::floor(low[i] / r) * r;
    header.position_cells[i] = static_cast<int>(std::ceil((high[i] - header.min[i]) / r));
  }
  // Headroom: the pre-pass sees most but not all of the manipulability range.
  header.manipulability_scale = best_manipulability > 0.0 ? 1.25 * best_manipulability : 1.0;
  StabilityMap map(header);
  extend(map, params_.samples, progress, stop);
  return map;
}

BuildProgress MapBuilder::extend(StabilityMap& map, std::uint64_t target, const ProgressCallback& progress,
                                 const std::atomic<bool>* stop) const {
  const MapHeader& h = map.header();
  require_input(h.robot_hash == model_->description_hash(),
                "map of robot '" + h.robot_name + "' does not match robot '" + model_->name() + "' (" +
                    model_->source() + "): description hashes differ");
  require_input(h.end_effector == params_.end_effector && h.tip_link == params_.tip_link &&
                    h.support == params_.support,
                "map is for end effector '" + h.end_effector + "' (" + h.tip_link + ", " + h.support +
                    "), not '" + params_.end_effector + "' (" + params_.tip_link + ", " + params_.support +
                    ")");
  const std::uint64_t chunk = static_cast<std::uint64_t>(params_.chunk_samples);
  require_input(h.samples % chunk == 0,
                "map holds " + std::to_string(h.samples) + " samples, not a whole number of chunks of " +
                    std::to_string(chunk) + "; resume it with the chunk_samples it was built with");
  const std::uint64_t first_chunk = h.samples / chunk;
  const std::uint64_t end_chunk = std::max(first_chunk, (target + chunk - 1) / chunk);
  int threads = params_.threads > 0 ? params_.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, threads);

  std::vector<Eigen::Isometry3d> soles;
  for (int sole : support_legs_) soles.push_back(sole == left_sole_ ? X_B_left_sole_ : X_B_right_sole_);
  const auto legs = leg_chains();
  std::vector<std::unique_ptr<Worker>> workers;
  for (int t = 0; t < threads; ++t) workers.push_back(std::make_unique<Worker>(*this, h.cell_count()));

  BuildProgress total;
  total.samples = h.samples;
  total.valid = h.valid_samples;
  total.target = end_chunk * chunk;
  const auto start = std::chrono::steady_clock::now();
  // Rounds of a few chunks per thread; `stop` is honoured between rounds, so what is merged is
  // always a prefix of chunks.
  const std::uint64_t round = static_cast<std::uint64_t>(threads) * 4;
  for (std::uint64_t begin = first_chunk; begin < end_chunk; begin += round) {
    const std::uint64_t end = std::min(end_chunk, begin + round);
    std::atomic<std::uint64_t> next{begin};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        Worker& w = *workers[t];
        for (std::uint64_t c = next++; c < end; c = next++) {
          run_chunk(*this, free_joints_, legs, soles, params_.seed, c, params_.chunk_samples,
                    params_.upper_body_per_pelvis, w.counts,
                    [&](const Eigen::VectorXd& q, const Evaluation& e) {
                      const std::int64_t cell = map.cell_of(e.X_BE.translation(), e.X_BE.linear());
                      if (cell < 0) {
                        ++w.counts.outside_bounds;
                        return;
                      }
                      ++w.counts.valid;
                      const std::uint8_t s = StabilityMap::quantize(e.stability);
                      if (s > w.stability[cell]) w.stability[cell] = s;
                      const std::uint8_t mq =
                          StabilityMap::quantize(w.tip_chain.manipulability(q) / h.manipulability_scale);
                      if (mq > w.manipulability[cell]) w.manipulability[cell] = mq;
                    });
        }
      });
    }
    for (auto& thread : pool) thread.join();
    BuildProgress now = total;
    for (const auto& w : workers) add(now, w->counts);
    now.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) progress(now);
    if (stop && stop->load()) {
      total.target = end * chunk;
      break;
    }
  }
  for (const auto& w : workers) {
    map.merge_max(w->stability, w->manipulability);
    add(total, w->counts);
  }
  total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  map.set_counts(total.samples, total.valid);
  return total;
}

}  // namespace afford::reachability
