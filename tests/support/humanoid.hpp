// The humanoid shipped in robots/, loaded once per test program.
#pragma once

#include <memory>
#include <string>

#include "afford/robot/robot_model.hpp"

namespace afford::test {

inline const std::string& humanoid_path() {
  static const std::string path = std::string(AFFORD_SOURCE_DIR) + "/robots/afford_humanoid.urdf";
  return path;
}

inline std::shared_ptr<const robot::RobotModel> humanoid() {
  static const auto model = robot::RobotModel::from_urdf_file(humanoid_path());
  return model;
}

}  // namespace afford::test
