// afford_msgs/AffordanceArray's pose table: the one reading of it that every consumer (fusion,
// the pipeline's summary and pictures, the visualizer) shares. Tested in
// tests/unit/foundation/test_conversions.cpp.
#pragma once

#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford_msgs/msg/AffordanceArray.h"

namespace afford::dds {

// The array's poses decoded once (a pose carries several labels); an affordance's poses looked up
// by its indices.
class AffordancePoses {
 public:
  AffordancePoses() = default;
  explicit AffordancePoses(const afford_msgs::msg::AffordanceArray& array) { assign(array); }
  // Decodes every pose of `array` (buffers reused); a bad pose is kept with its reason and
  // refused only when an affordance refers to it.
  void assign(const afford_msgs::msg::AffordanceArray& array);
  // The end-effector poses of `a`: one, or two (left, right). Throws InvalidInput naming the
  // affordance, the index and what is wrong with it: not one or two indices, an index past the
  // table, or the pose it names not finite or far from unit. The vector is this reader's own
  // buffer, valid until its next call: copy what must outlive it.
  const std::vector<geometry::Pose3>& of(const afford_msgs::msg::Affordance& a) const;
  std::size_t size() const { return poses_.size(); }

 private:
  std::vector<geometry::Pose3> poses_;
  std::vector<std::string> bad_;  // per pose: why it does not decode, or empty
  mutable std::vector<geometry::Pose3> out_;
};

// Builds an array's pose table: `index(key, pose)` gives the table index of the pose the caller
// calls `key` (its own pose index, as the hierarchy's extraction numbers its samples), adding it
// the first time.
class AffordancePoseTable {
 public:
  // Starts a table for keys 0..keys-1 on `array`, whose poses are cleared.
  void reset(afford_msgs::msg::AffordanceArray& array, std::size_t keys);
  std::uint32_t index(std::size_t key, const geometry::Pose3& pose);

 private:
  afford_msgs::msg::AffordanceArray* array_ = nullptr;
  std::vector<std::uint32_t> of_key_;
};

}  // namespace afford::dds
