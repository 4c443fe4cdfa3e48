#include "afford/hypothesis_fusion/snapshot.hpp"

#include <fmt/format.h>

#include "afford/common/binary_file.hpp"
#include "afford/common/error.hpp"

namespace afford::hypothesis_fusion {
namespace {

constexpr binary::Format kFormat{{'A', 'F', 'F', 'S', 'N', 'A', 'P', '\0'},
                                 kSnapshotVersion,
                                 "a fusion snapshot",
                                 "delete it; fusion starts empty and writes a new one"};

}  // namespace

void save_snapshot(const Fusion& fusion, const std::string& path, double saved_at) {
  binary::Writer w;
  w.put<std::uint64_t>(fusion.next_id());
  w.put<double>(saved_at);
  w.put<std::uint64_t>(fusion.hypotheses().size());
  for (const auto& h : fusion.hypotheses()) {
    w.put<std::uint64_t>(h.id);
    w.put_pose(h.filter.mean());
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) w.put<double>(h.filter.covariance()(r, c));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.X_AE.size()));
    for (const auto& X : h.X_AE) w.put_pose(X);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.primitive_ids.size()));
    for (auto id : h.primitive_ids) w.put<std::uint32_t>(id);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.beliefs.size()));
    for (const auto& b : h.beliefs) {
      w.put_string(b.label);
      w.put<std::uint8_t>(b.source);
      w.put<double>(b.certainty);
      w.put<double>(b.existence.probability());
      w.put<std::uint32_t>(b.observation_count);
      w.put<std::uint32_t>(b.streams);
    }
    for (double t : {h.first_seen, h.last_seen, h.last_update}) w.put<double>(t);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.samples.size()));
    for (const auto& sample : h.samples) {
      w.put<double>(sample.certainty);
      for (const auto& X : sample.X_AE) w.put_pose(X);  // as many as X_AE above
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) w.put<double>(h.spread(r, c));
    for (int k = 0; k < 3; ++k) w.put<double>(h.extent[k]);
  }
  binary::write_file(path, kFormat, w.bytes());
}

Snapshot load_snapshot(const std::string& path, double ukf_alpha) {
  const std::string bytes = binary::read_file(path, kFormat);
  binary::Reader r(bytes, path);
  Snapshot s;
  s.next_id = r.get<std::uint64_t>("next_id");
  s.saved_at = r.number("saved_at");
  const auto count = r.get<std::uint64_t>("hypothesis count");
  // The smallest hypothesis: id, mean, covariance, four counts, three times, spread, extent.
  constexpr std::size_t kMinBytes = 8 + 7 * 8 + 36 * 8 + 4 * 4 + 3 * 8 + 12 * 8;
  if (count > r.remaining() / kMinBytes) {
    r.fail(fmt::format("hypothesis count {} does not fit the file", count));
  }
  s.hypotheses.reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string at = fmt::format("hypothesis {}", i);
    Hypothesis h{r.get<std::uint64_t>(at + " id"),
                 PoseUkf(Pose3(), Matrix6d::Identity(), ukf_alpha),
                 {},
                 {},
                 {},
                 0,
                 0,
                 0,
                 {},
                 Eigen::Matrix3d::Zero(),
                 Eigen::Vector3d::Zero()};
    const Pose3 mean = r.pose(at + " mean");
    Matrix6d P;
    for (int row = 0; row < 6; ++row)
      for (int c = 0; c < 6; ++c) P(row, c) = r.number(at + " covariance");
    if (!P.isApprox(P.transpose(), 1e-9) || P.diagonal().minCoeff() < 0.0) {
      r.fail(fmt::format("{} (id {}) covariance is not symmetric with a non-negative diagonal", at, h.id));
    }
    h.filter = PoseUkf(mean, P, ukf_alpha);
    const std::uint32_t ne = r.count(at + " end-effector count", 7 * 8, 2);
    for (std::uint32_t k = 0; k < ne; ++k) h.X_AE.push_back(r.pose(at + " end effector"));
    const std::uint32_t np = r.count(at + " primitive count", 4, 2);
    for (std::uint32_t k = 0; k < np; ++k)
      h.primitive_ids.push_back(r.get<std::uint32_t>(at + " primitive id"));
    const std::uint32_t nb = r.count(at + " belief count", 4 + 1 + 8 + 8 + 4 + 4, 1024);
    for (std::uint32_t k = 0; k < nb; ++k) {
      AffordanceBelief b;
      b.label = r.string(at + " belief label");
      b.source = r.get<std::uint8_t>(at + " belief source");
      b.certainty = r.number(at + " belief certainty");
      const double p = r.number(at + " belief existence");
      if (b.certainty < 0.0 || b.certainty > 1.0 || p < 0.0 || p > 1.0) {
        r.fail(fmt::format("{} belief '{}': certainty {} or existence {} outside [0, 1]", at,
                           printable(b.label), b.certainty, p));
      }
      b.existence = Existence::with_probability(p);
      b.observation_count = r.get<std::uint32_t>(at + " belief observation_count");
      b.streams = r.get<std::uint32_t>(at + " belief streams");
      h.beliefs.push_back(std::move(b));
    }
    h.first_seen = r.number(at + " first_seen");
    h.last_seen = r.number(at + " last_seen");
    h.last_update = r.number(at + " last_update");
    const std::uint32_t ns = r.count(at + " sample count", 8 + ne * 7 * 8, 1u << 16);
    for (std::uint32_t k = 0; k < ns; ++k) {
      ActionSample sample;
      sample.certainty = r.number(at + " sample certainty");
      if (sample.certainty < 0.0 || sample.certainty > 1.0) {
        r.fail(fmt::format("{} sample certainty {} outside [0, 1]", at, sample.certainty));
      }
      for (std::uint32_t e = 0; e < ne; ++e) sample.X_AE.push_back(r.pose(at + " sample end effector"));
      h.samples.push_back(std::move(sample));
    }
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 3; ++c) h.spread(row, c) = r.number(at + " spread");
    if (!h.spread.isApprox(h.spread.transpose(), 1e-9) || h.spread.diagonal().minCoeff() < 0.0) {
      r.fail(at + " spread is not symmetric with a non-negative diagonal");
    }
    for (int k = 0; k < 3; ++k) h.extent[k] = r.number(at + " extent");
    s.hypotheses.push_back(std::move(h));
  }
  r.expect_end("the last hypothesis");
  return s;
}

}  // namespace afford::hypothesis_fusion
