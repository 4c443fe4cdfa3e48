#include "afford/common/tf_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace afford::tf {

namespace {

std::string strip(const std::string& frame) {
  std::size_t i = 0;
  while (i < frame.size() && frame[i] == '/') ++i;
  return frame.substr(i);
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f s", s);
  return text;
}

double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

Buffer::Buffer(BufferParams params) : params_(params) {}

std::string Buffer::set(const std::string& parent_in, const std::string& child_in,
                        const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation,
                        std::int64_t stamp_ns, bool is_static) {
  const std::string parent = strip(parent_in), child = strip(child_in);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto refuse = [&](const std::string& why) {
    ++refused_;
    return "transform '" + parent + "' -> '" + child + "' refused: " + why;
  };
  if (parent.empty() || child.empty()) return refuse("empty frame name");
  if (parent == child) return refuse("a frame cannot be its own parent");
  if (!translation.allFinite() || !rotation.coeffs().allFinite()) return refuse("a value is not finite");
  const double norm2 = rotation.squaredNorm();
  if (std::abs(norm2 - 1.0) > 0.01) {
    return refuse("quaternion is not normalized (squared norm " + std::to_string(norm2) + ")");
  }
  // The parent must not descend from the child: walk up from the parent.
  for (std::string f = parent; !f.empty();) {
    const auto it = frames_.find(f);
    if (it == frames_.end()) break;
    if (it->second.parent == child) {
      return refuse("it would close a loop ('" + parent + "' already descends from '" + child + "')");
    }
    f = it->second.parent;
  }
  Frame& frame = frames_[child];
  if (frame.parent != parent || frame.is_static != is_static) {
    frame.parent = parent;
    frame.is_static = is_static;
    frame.history.clear();
  }
  const Sample sample{is_static ? 0 : stamp_ns, geometry::Pose3(rotation, translation)};
  auto& h = frame.history;
  if (is_static) {
    h.assign(1, sample);
  } else {
    const auto cache_ns = static_cast<std::int64_t>(params_.cache_seconds * 1e9);
    if (!h.empty() && stamp_ns < h.back().stamp_ns - cache_ns) {
      return refuse("stamp " + seconds(ns_to_s(stamp_ns)) + " is older than the history kept (" +
                    seconds(params_.cache_seconds) + " behind the newest, " +
                    seconds(ns_to_s(h.back().stamp_ns)) + ")");
    }
    const auto at = std::lower_bound(h.begin(), h.end(), stamp_ns,
                                     [](const Sample& s, std::int64_t t) { return s.stamp_ns < t; });
    if (at != h.end() && at->stamp_ns == stamp_ns) {
      *at = sample;
    } else {
      h.insert(at, sample);
    }
    while (!h.empty() && h.front().stamp_ns < h.back().stamp_ns - cache_ns) h.pop_front();
    while (h.size() > std::max<std::size_t>(params_.max_per_frame, 1)) h.pop_front();
  }
  ++accepted_;
  return "";
}

std::vector<std::string> Buffer::chain(const std::string& frame) const {
  std::vector<std::string> c{frame};
  for (auto it = frames_.find(frame); it != frames_.end(); it = frames_.find(c.back())) {
    c.push_back(it->second.parent);
  }
  return c;
}

std::string Buffer::transform_at(const std::string& child, const Frame& f, std::int64_t t, double tolerance_s,
                                 geometry::Pose3& X_PC) const {
  const auto& h = f.history;
  if (f.is_static) {
    X_PC = h.front().X_PC;
    return "";
  }
  const std::string edge = "'" + f.parent + "' -> '" + child + "'";
  if (t >= h.back().stamp_ns) {
    const double late = ns_to_s(t - h.back().stamp_ns);
    if (late > tolerance_s) {
      return edge + " is stale: its newest transform is " + seconds(late) +
             " older than the time asked for (" + seconds(ns_to_s(t)) + ", tolerance " +
             seconds(tolerance_s) + ")";
    }
    X_PC = h.back().X_PC;
    return "";
  }
  if (t < h.front().stamp_ns) {
    return edge + " has no transform that old: the time asked for (" + seconds(ns_to_s(t)) + ") is " +
           seconds(ns_to_s(h.front().stamp_ns - t)) + " before its oldest (history " +
           seconds(params_.cache_seconds) + ")";
  }
  const auto next =
      std::upper_bound(h.begin(), h.end(), t, [](std::int64_t v, const Sample& s) { return v < s.stamp_ns; });
  const auto prev = next - 1;
  if (prev->stamp_ns == t) {
    X_PC = prev->X_PC;
    return "";
  }
  const double a =
      static_cast<double>(t - prev->stamp_ns) / static_cast<double>(next->stamp_ns - prev->stamp_ns);
  X_PC = geometry::Pose3(prev->X_PC.rotation().slerp(a, next->X_PC.rotation()),
                         (1.0 - a) * prev->X_PC.translation() + a * next->X_PC.translation());
  return "";
}

Lookup Buffer::lookup(const std::string& target_in, const std::string& source_in, std::int64_t stamp_ns,
                      double tolerance_s) const {
  const std::string target = strip(target_in), source = strip(source_in);
  Lookup result;
  result.stamp_ns = stamp_ns;
  if (target == source) {
    result.ok = true;
    return result;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string* f : {&source, &target}) {
    if (known(*f)) continue;
    std::string names;
    std::set<std::string> all;
    for (const auto& [child, frame] : frames_) all.insert(child), all.insert(frame.parent);
    std::size_t n = 0;
    for (const auto& name : all) {
      if (n++ == 12) {
        names += ", ...";
        break;
      }
      names += (names.empty() ? "" : ", ") + name;
    }
    result.error = "frame '" + *f + "' is unknown (" +
                   (all.empty() ? "no transform received yet" : "known: " + names) + ")";
    return result;
  }
  const auto source_chain = chain(source), target_chain = chain(target);
  const auto ancestor =
      std::find_first_of(source_chain.begin(), source_chain.end(), target_chain.begin(), target_chain.end());
  if (ancestor == source_chain.end()) {
    result.error = "frames '" + target + "' and '" + source +
                   "' are not connected (their trees have roots '" + target_chain.back() + "' and '" +
                   source_chain.back() + "')";
    return result;
  }
  const std::size_t source_edges = static_cast<std::size_t>(ancestor - source_chain.begin());
  const std::size_t target_edges = static_cast<std::size_t>(
      std::find(target_chain.begin(), target_chain.end(), *ancestor) - target_chain.begin());
  // Time 0: the newest time every moving link of the chain covers.
  std::int64_t t = stamp_ns;
  if (t == 0) {
    bool moving = false;
    for (const auto* c : {&source_chain, &target_chain}) {
      const std::size_t edges = c == &source_chain ? source_edges : target_edges;
      for (std::size_t i = 0; i < edges; ++i) {
        const Frame& f = frames_.at((*c)[i]);
        if (f.is_static) continue;
        t = moving ? std::min(t, f.history.back().stamp_ns) : f.history.back().stamp_ns;
        moving = true;
      }
    }
  }
  result.stamp_ns = t;
  // X_A_S and X_A_T, A the common ancestor, by composing each chain's transforms upwards.
  const auto compose = [&](const std::vector<std::string>& c, std::size_t edges, geometry::Pose3& X_A) {
    X_A = geometry::Pose3();
    for (std::size_t i = 0; i < edges; ++i) {
      geometry::Pose3 X_PC;
      const std::string why = transform_at(c[i], frames_.at(c[i]), t, tolerance_s, X_PC);
      if (!why.empty()) return why;
      X_A = X_PC * X_A;
    }
    return std::string();
  };
  geometry::Pose3 X_AS, X_AT;
  std::string why = compose(source_chain, source_edges, X_AS);
  if (why.empty()) why = compose(target_chain, target_edges, X_AT);
  if (!why.empty()) {
    result.error = "no transform '" + target + "' -> '" + source + "': " + why;
    return result;
  }
  result.transform = X_AT.inverse() * X_AS;
  result.ok = true;
  return result;
}

bool Buffer::known(const std::string& frame) const {
  if (frames_.count(frame)) return true;
  return std::any_of(frames_.begin(), frames_.end(),
                     [&](const auto& kv) { return kv.second.parent == frame; });
}

bool Buffer::has_frame(const std::string& frame) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return known(strip(frame));
}

std::size_t Buffer::accepted() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return accepted_;
}

std::size_t Buffer::refused() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refused_;
}

void Buffer::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  frames_.clear();
}

}  // namespace afford::tf
