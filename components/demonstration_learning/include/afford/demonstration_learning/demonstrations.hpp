// Grasp demonstrations (demonstration paper III): the object's blob feature b (2x2 second-moment
// matrix of its image segment), its centroid, and the hand pose in the object frame (a frame at
// the centroid with the camera's axes; the paper has no object orientation).
//
// File format: one demonstration per line, whitespace-separated, '#' starts a comment:
//   object_id  b00 b01 b10 b11  cx cy cz  px py pz  qx qy qz qw
// (blob in px^2, centroid in the camera or world frame [m], hand position in the object frame
// [m], hand orientation as a unit quaternion).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace afford::demonstration_learning {

struct Demonstration {
  std::string object_id;
  Eigen::Matrix2d blob = Eigen::Matrix2d::Identity();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond hand_orientation = Eigen::Quaterniond::Identity();
};

// Throws InvalidInput naming `what` and the field: an empty or blank object id, a blob that is not
// symmetric positive definite, a non-finite value, a quaternion far from unit (> 1e-3); a nearly
// unit quaternion is normalized.
void validate(Demonstration& d, const std::string& what);

struct LineError {
  int line = 0;
  std::string message;
};

// Reads a demonstration file. A malformed line is reported in `errors` (line number and what is
// wrong) and skipped; the rest are returned. Throws InvalidInput when the file cannot be read.
std::vector<Demonstration> read_demonstrations(const std::string& path, std::vector<LineError>& errors);
// Parses one line; false (and `error`) for a malformed one, false without error for a blank or
// comment line.
bool parse_demonstration(const std::string& line, Demonstration& out, std::string& error);
// One line, without the newline, that parse_demonstration reads back exactly (17 significant
// digits).
std::string format_demonstration(const Demonstration& d);

}  // namespace afford::demonstration_learning
