// A synthetic grasping world for training and evaluating the model without a robot: upright
// boxes and cylinders on a table, their blob features as a camera in front sees them, a grasp
// oracle that decides whether a hand pose grasps an object, demonstrations of the grasp types
// the oracle accepts, and the paper's naive baseline (VI).
//
// Object frame: at the centroid, x away from the camera (depth), y left (width), z up (height);
// the table is at z = -height/2. Hand frame (our end-effector convention): z out of the palm into
// the object (approach), y along the fingers, x the closing direction between thumb and fingers.
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "afford/demonstration_learning/demonstrations.hpp"
#include "afford/demonstration_learning/model.hpp"

namespace afford::demonstration_learning {

struct SyntheticObject {
  std::string id;
  bool cylinder = false;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.1);  // x, y, z extents [m] (cylinder: 2r, 2r, h)
};

struct HandModel {
  double span = 0.13;       // widest closing [m]: ARMAR-III's hand span (hierarchy paper Table I)
  double min_width = 0.01;  // narrowest that still holds [m]
  double reach = 0.08;      // how far in front of the palm the fingers close [m]
  double standoff = 0.03;   // palm to surface in demonstrations [m]
  double approach_tolerance = 30.0 * M_PI / 180;  // palm normal vs the face's inward normal
  double closing_tolerance = 30.0 * M_PI / 180;   // closing axis vs the object's axis it closes across
};

// The blob feature: second moments of the object's silhouette seen from the camera at `depth`
// along x with focal length `focal` [px]: diag(width^2, height^2) / 12 (a uniform rectangle) in
// px^2, with multiplicative noise `noise` per entry.
Eigen::Matrix2d blob_feature(const SyntheticObject& object, double focal, double depth, double noise,
                             std::mt19937_64& rng);

// The oracle: the ray from the palm along its approach axis must hit the object within `reach`
// (the palm outside the object), approach the face it hits squarely (within the tolerance), close
// across an extent between min_width and span (a box's side, a cylinder's diameter, or its height
// when closing along the axis), and come from above the table.
bool grasp_succeeds(const SyntheticObject& object, const Eigen::Vector3d& p_OH,
                    const Eigen::Quaterniond& q_OH, const HandModel& hand);

// The planted grasp types: 0 top (palm down, closing across x or y), 1 front (from the camera
// side, closing across y), 2 side (from the right, closing across x). Each returns the nominal
// hand pose for the object; empty when the oracle refuses it for this object.
struct PlantedGrasp {
  int type = 0;
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
};
std::vector<PlantedGrasp> planted_grasps(const SyntheticObject& object, const HandModel& hand);

// Objects come in families (a can, a tall box, a flat box by default): members share a shape and
// vary in size by +-`jitter` per dimension, so a family's grasp of one type is one affordance
// shared by its members, the planted affordance the model should recover (label: family * 3 +
// grasp type).
struct ObjectFamily {
  std::string name;
  bool cylinder = false;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.1);
};
std::vector<ObjectFamily> default_families();
SyntheticObject family_member(const ObjectFamily& family, int index, double jitter, std::mt19937_64& rng);

// `per_type` noisy demonstrations (position sigma, orientation sigma) of every planted grasp the
// oracle accepts; `types` receives the planted type of each.
std::vector<Demonstration> demonstrate(const SyntheticObject& object, const HandModel& hand, int per_type,
                                       double position_sigma, double orientation_sigma, double focal,
                                       double depth, double blob_noise, std::mt19937_64& rng,
                                       std::vector<int>* types = nullptr);

// A study like the paper's (VI): members of every family, the first `train_per_family` of each
// demonstrated for training (planted label family * 3 + type), the rest novel test objects with
// their own demonstrations held out.
struct SyntheticWorldParams {
  int train_per_family = 6;         // 3 families: 18 training objects (the paper: 19)
  int test_per_family = 4;          // 12 test objects, as the paper's
  int per_type = 5;                 // demonstrations per grasp type and object (the paper: five)
  double position_sigma = 0.008;    // m
  double orientation_sigma = 0.07;  // rad (4 degrees)
  double focal = 580.0;             // px
  double depth = 1.0;               // m, camera to object
  double blob_noise = 0.05;         // relative
  double jitter = 0.08;             // relative size variation in a family
};
struct SyntheticWorld {
  std::vector<Demonstration> train, test;
  std::vector<int> planted;  // per training demonstration
  std::vector<SyntheticObject> test_objects;
};
SyntheticWorld make_world(const SyntheticWorldParams& params, std::uint64_t seed);

// The paper's naive model (VI): points on the upper hemisphere around the centroid with radius
// half the object's longest dimension (from the blob), the palm facing the centroid, a uniform
// random roll about that ray.
std::vector<GraspCandidate> naive_candidates(const Eigen::Matrix2d& blob, double focal, double depth, int n,
                                             std::mt19937_64& rng);
// The naive model as a density over the same features the learned model scores (position and
// orientation feature): positions on that hemisphere blurred by `radial_sigma` (radially, and
// fading out below the equator), orientation features uniform over Q.
double naive_log_likelihood(const Demonstration& d, double focal, double depth, int orientations,
                            double radial_sigma = 0.02);

}  // namespace afford::demonstration_learning
