#include "afford/dds/affordance_array.hpp"

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::dds {

void AffordancePoses::assign(const afford_msgs::msg::AffordanceArray& array) {
  poses_.resize(array.poses().size());
  bad_.assign(array.poses().size(), std::string());
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    try {
      poses_[i] = from_msg(array.poses()[i]);
    } catch (const InvalidInput& e) {
      bad_[i] = e.what();
    }
  }
}

const std::vector<geometry::Pose3>& AffordancePoses::of(const afford_msgs::msg::Affordance& a) const {
  const auto& indices = a.pose_indices();
  const std::string at = "affordance '" + a.label() + "': ";
  require_input(indices.size() == 1 || indices.size() == 2,
                at + "pose_indices has " + std::to_string(indices.size()) + " entries; one or two expected");
  out_.clear();
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::uint32_t i = indices[k];
    require_input(i < poses_.size(), at + "pose_indices[" + std::to_string(k) + "] = " + std::to_string(i) +
                                         " is past the array's " + std::to_string(poses_.size()) + " poses");
    require_input(bad_[i].empty(), at + "poses[" + std::to_string(i) + "]: " + bad_[i]);
    out_.push_back(poses_[i]);
  }
  return out_;
}

void AffordancePoseTable::reset(afford_msgs::msg::AffordanceArray& array, std::size_t keys) {
  array_ = &array;
  array.poses().clear();
  of_key_.assign(keys, ~std::uint32_t(0));
}

std::uint32_t AffordancePoseTable::index(std::size_t key, const geometry::Pose3& pose) {
  if (key >= of_key_.size()) of_key_.resize(key + 1, ~std::uint32_t(0));
  std::uint32_t& i = of_key_[key];
  if (i == ~std::uint32_t(0)) {
    i = static_cast<std::uint32_t>(array_->poses().size());
    array_->poses().emplace_back();
    to_msg(pose, array_->poses().back());
  }
  return i;
}

}  // namespace afford::dds
