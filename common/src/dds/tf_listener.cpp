#include "afford/dds/tf_listener.hpp"

#include "afford/common/error.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/participant.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace afford::dds {

namespace {
constexpr std::size_t kMaxTransformsPerMessage = 100000;
}  // namespace

struct TfListener::Readers {
  std::optional<Reader<tf2_msgs::msg::TFMessagePubSubType>> dynamic, fixed;
};

TfListener::TfListener(Node& node, const tf::TfParams& params)
    : node_(node),
      params_(params),
      buffer_([&] {
        require_input(std::isfinite(params.tolerance) && params.tolerance >= 0.0,
                      "tf.tolerance must not be negative");
        require_input(std::isfinite(params.cache_seconds) && params.cache_seconds > 0.0,
                      "tf.cache_seconds must be positive");
        tf::BufferParams b;
        b.cache_seconds = params.cache_seconds;
        return b;
      }()),
      readers_(std::make_unique<Readers>()) {
  if (!params.use_tf) return;
  const auto take = [this](const std::string& topic, bool is_static) {
    return [this, topic, is_static](tf2_msgs::msg::TFMessage& m,
                                    const eprosima::fastdds::dds::SampleInfo& info) {
      if (m.transforms().size() > kMaxTransformsPerMessage) {
        node_.count("bad_inputs");
        node_.report_error(topic + ": " + std::to_string(m.transforms().size()) +
                           " transforms in one message (at most " + std::to_string(kMaxTransformsPerMessage) +
                           "); message ignored");
        return;
      }
      std::size_t refused = 0, foreign = 0;
      std::string first_reason, first_foreign;
      std::array<std::uint8_t, 16> writer{};
      for (std::size_t i = 0; i < writer.size(); ++i) writer[i] = info.publication_handle.value[i];
      for (const auto& t : m.transforms()) {
        if (!authority(t.child_frame_id(), is_static, writer)) {
          if (foreign++ == 0) first_foreign = printable(t.child_frame_id(), 64);
          continue;
        }
        const auto& r = t.transform().rotation();
        const auto& p = t.transform().translation();
        const std::string why =
            buffer_.set(t.header().frame_id(), t.child_frame_id(),
                        Eigen::Quaterniond(r.w(), r.x(), r.y(), r.z()), Eigen::Vector3d(p.x(), p.y(), p.z()),
                        tf::to_ns(t.header().stamp().sec(), t.header().stamp().nanosec()), is_static);
        if (!why.empty() && refused++ == 0) first_reason = why;
      }
      if (foreign > 0) {
        node_.count("foreign_writer_samples", foreign);
        report(topic + "\nforeign", [&] {
          return topic + ": frame '" + first_foreign + "'" +
                 (foreign > 1 ? " (and " + std::to_string(foreign - 1) + " more in the message)" : "") +
                 " from a writer other than the one that gives it; refused while that one is matched";
        });
      }
      if (refused == 0) return;
      node_.count("bad_transforms", refused);
      report(topic, [&] {
        return topic + ": " + first_reason +
               (refused > 1 ? " (and " + std::to_string(refused - 1) + " more in the message)" : "") +
               "; the message's other transforms are kept";
      });
    };
  };
  readers_->dynamic.emplace(node.participant(), "/tf", "tf", take("/tf", false), node.error_handler());
  readers_->fixed.emplace(node.participant(), "/tf_static", "tf_static", take("/tf_static", true),
                          node.error_handler());
}

TfListener::~TfListener() = default;

bool TfListener::authority(const std::string& child_frame, bool is_static,
                           const std::array<std::uint8_t, 16>& writer) {
  std::lock_guard<std::mutex> lock(authority_mutex_);
  auto [it, inserted] = authorities_.try_emplace({child_frame, is_static}, writer);
  if (inserted || it->second == writer) return true;
  // The authority's writer gone (its node stopped or restarted): this one takes over. While the
  // readers are being made (a sample can arrive before the reader object is), the authority holds.
  const auto& reader = is_static ? readers_->fixed : readers_->dynamic;
  eprosima::fastrtps::rtps::InstanceHandle_t owner;
  for (std::size_t i = 0; i < it->second.size(); ++i) owner.value[i] = it->second[i];
  if (reader && !reader->writer_matched(owner)) {
    it->second = writer;
    return true;
  }
  return false;
}

std::optional<geometry::Pose3> TfListener::lookup(const std::string& target, const std::string& source,
                                                  std::int64_t stamp_ns, const std::string& purpose) {
  if (!params_.use_tf || !active()) return std::nullopt;
  const auto found = buffer_.lookup(target, source, stamp_ns, params_.tolerance);
  if (found) return found.transform;
  node_.count("tf_lookup_failures");
  report(target + "\n" + source, [&] { return "/tf: " + found.error + " (" + purpose + ")"; });
  return std::nullopt;
}

void TfListener::report(const std::string& key, const std::function<std::string()>& message) {
  {
    std::lock_guard<std::mutex> lock(report_mutex_);
    auto& last = last_report_[key];
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::seconds(1)) return;
    last = now;
  }
  node_.report_error(message());
}

}  // namespace afford::dds
