// A transform tree with history, as tf2 keeps one: frames linked child -> parent by time-stamped
// transforms (tf2_msgs/TFMessage on /tf) or by static ones (/tf_static), chains composed through
// the common ancestor, stamps interpolated (linear translation, slerp rotation), a bounded history
// per frame, and lookups that say which frame is missing or how stale the chain is. Pure C++; the
// DDS side is afford/dds/tf_listener.hpp. Thread-safe.
//
// Conventions: a transform named (parent, child) is X_PC, the pose of the child in the parent
// (geometry_msgs/TransformStamped's header.frame_id and child_frame_id). lookup(target, source)
// gives X_TS: p_T = X_TS * p_S.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"

namespace afford::tf {

struct BufferParams {
  double cache_seconds = 10.0;       // history kept per frame behind its newest stamp (tf2's default)
  std::size_t max_per_frame = 4096;  // and at most this many stamps per frame
};

// How a component uses /tf (its `tf` parameters).
struct TfParams {
  bool use_tf = true;           // read /tf and /tf_static
  double tolerance = 0.1;       // a stamp at most this much newer than the newest /tf is still served [s]
  double cache_seconds = 10.0;  // history kept per frame [s]

  template <class Visitor>
  void visit(Visitor& v) {
    v("use_tf", use_tf,
      "take poses from /tf and /tf_static when they give them (the pose topics are the fallback)");
    v("tolerance", tolerance, "a stamp at most this much newer than the newest /tf is still served [s]");
    v("cache_seconds", cache_seconds, "history of /tf kept per frame [s]");
  }
};

// The answer of a lookup: the transform, or why there is none.
struct Lookup {
  bool ok = false;
  geometry::Pose3 transform;  // X_target_source
  std::int64_t stamp_ns = 0;  // the time the chain was evaluated at
  std::string error;
  explicit operator bool() const { return ok; }
};

class Buffer {
 public:
  explicit Buffer(BufferParams params = {});

  // Adds the transform X_parent_child (rotation, translation) at `stamp_ns` (nanoseconds; static ones hold at
  // every time). Returns "" when accepted, else why it was refused: empty or equal frame names, a non-finite
  // value, a quaternion whose squared norm is off 1 by more than 0.01 (tf2's test; closer ones
  // are normalized), a parent that would close a loop. A child that changes parent starts a new
  // history under the new one. Leading '/' in frame names is dropped, as tf2 does.
  std::string set(const std::string& parent, const std::string& child, const Eigen::Quaterniond& rotation,
                  const Eigen::Vector3d& translation, std::int64_t stamp_ns, bool is_static);

  // X_target_source at `stamp_ns`, or, with stamp_ns == 0, at the newest time the whole chain
  // covers. A stamp newer than a moving link's newest transform by at most `tolerance_s` uses
  // that newest transform (cameras stamp frames a little after the robot's last /tf).
  Lookup lookup(const std::string& target, const std::string& source, std::int64_t stamp_ns,
                double tolerance_s = 0.0) const;

  bool has_frame(const std::string& frame) const;
  std::size_t accepted() const;
  std::size_t refused() const;
  void clear();

 private:
  struct Sample {
    std::int64_t stamp_ns;
    geometry::Pose3 X_PC;
  };
  struct Frame {
    std::string parent;
    bool is_static = false;
    std::deque<Sample> history;  // ascending stamps; one sample when static
  };
  // Whether `frame` is a child or a parent of a transform (caller holds the mutex).
  bool known(const std::string& frame) const;
  // The parent chain of `frame` up to its root, `frame` first (caller holds the mutex).
  std::vector<std::string> chain(const std::string& frame) const;
  std::string transform_at(const std::string& child, const Frame& f, std::int64_t t, double tolerance_s,
                           geometry::Pose3& X_PC) const;

  BufferParams params_;
  mutable std::mutex mutex_;
  std::map<std::string, Frame> frames_;  // by child frame
  std::size_t accepted_ = 0, refused_ = 0;
};

// Nanoseconds of a ROS 2 builtin_interfaces/Time.
inline std::int64_t to_ns(std::int32_t sec, std::uint32_t nanosec) {
  return static_cast<std::int64_t>(sec) * 1000000000LL + static_cast<std::int64_t>(nanosec);
}

}  // namespace afford::tf
