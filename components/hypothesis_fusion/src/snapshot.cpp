#include "afford/hypothesis_fusion/snapshot.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "afford/common/error.hpp"
#include "afford/common/hash.hpp"

namespace afford::hypothesis_fusion {
namespace {

constexpr char kMagic[8] = {'A', 'F', 'F', 'S', 'N', 'A', 'P', '\0'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;

// The checksum of everything after the header.
std::uint64_t payload_checksum(const std::string& bytes) {
  return fnv1a64(bytes.data() + kHeaderBytes, bytes.size() - kHeaderBytes);
}

// Little-endian on the x86-64 and ARM64 hosts afford runs on; the header's magic and the
// checksum catch a file from anywhere else.
class Writer {
 public:
  template <class T>
  void put(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    bytes.append(raw, sizeof(T));
  }
  void pose(const Pose3& X) {
    const Eigen::Vector3d& t = X.translation();
    const Eigen::Quaterniond& q = X.rotation();
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) put(v);
  }
  std::string bytes;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t at, const std::string& path)
      : bytes_(bytes), at_(at), path_(path) {}
  template <class T>
  T get(const std::string& field) {
    if (bytes_.size() - at_ < sizeof(T)) {
      throw InvalidInput(path_ + ": truncated at byte " + std::to_string(at_) + " (reading " + field + ")");
    }
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  double number(const std::string& field) {
    const double v = get<double>(field);
    if (!std::isfinite(v)) throw InvalidInput(path_ + ": " + field + " is not finite");
    return v;
  }
  // A count of items of at least `item_bytes` each, checked against the bytes left.
  std::uint32_t count(const std::string& field, std::size_t item_bytes, std::uint32_t max) {
    const auto n = get<std::uint32_t>(field);
    if (n > max || n * item_bytes > bytes_.size() - at_) {
      throw InvalidInput(path_ + ": " + field + " = " + std::to_string(n) + " does not fit the file");
    }
    return n;
  }
  Pose3 pose(const std::string& field) {
    double v[7];
    for (double& x : v) x = number(field);
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    // Written from unit quaternions in double precision: anything else is corruption.
    if (std::abs(q.norm() - 1.0) > 1e-9) {
      throw InvalidInput(path_ + ": " + field + " rotation is not a unit quaternion (norm " +
                         std::to_string(q.norm()) + ")");
    }
    return Pose3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
  }
  std::string text(const std::string& field) {
    const std::uint32_t n = count(field + " length", 1, 4096);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  bool done() const { return at_ == bytes_.size(); }
  std::size_t at() const { return at_; }

 private:
  const std::string& bytes_;
  std::size_t at_;
  const std::string& path_;
};

}  // namespace

void save_snapshot(const Fusion& fusion, const std::string& path, double saved_at) {
  Writer w;
  w.bytes.assign(kHeaderBytes, '\0');  // filled in below
  w.put<std::uint64_t>(fusion.next_id());
  w.put<double>(saved_at);
  w.put<std::uint64_t>(fusion.hypotheses().size());
  for (const auto& h : fusion.hypotheses()) {
    w.put<std::uint64_t>(h.id);
    w.pose(h.filter.mean());
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) w.put<double>(h.filter.covariance()(r, c));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.X_AE.size()));
    for (const auto& X : h.X_AE) w.pose(X);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.primitive_ids.size()));
    for (auto id : h.primitive_ids) w.put<std::uint32_t>(id);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.beliefs.size()));
    for (const auto& b : h.beliefs) {
      w.put<std::uint32_t>(static_cast<std::uint32_t>(b.label.size()));
      w.bytes += b.label;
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
      for (const auto& X : sample.X_AE) w.pose(X);  // as many as X_AE above
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) w.put<double>(h.spread(r, c));
    for (int k = 0; k < 3; ++k) w.put<double>(h.extent[k]);
  }
  // Header: magic, version, reserved, payload size, checksum.
  std::memcpy(w.bytes.data(), kMagic, 8);
  const std::uint32_t version = kSnapshotVersion, reserved = 0;
  const std::uint64_t payload = w.bytes.size() - kHeaderBytes, sum = payload_checksum(w.bytes);
  std::memcpy(w.bytes.data() + 8, &version, 4);
  std::memcpy(w.bytes.data() + 12, &reserved, 4);
  std::memcpy(w.bytes.data() + 16, &payload, 8);
  std::memcpy(w.bytes.data() + 24, &sum, 8);

  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw InvalidInput(partial + ": cannot open for writing");
    out.write(w.bytes.data(), static_cast<std::streamsize>(w.bytes.size()));
    if (!out) throw InvalidInput(partial + ": write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw InvalidInput(path + ": cannot replace it with " + partial + ": " + ec.message());
}

Snapshot load_snapshot(const std::string& path, double ukf_alpha) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": no such snapshot file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw InvalidInput(path + ": not a fusion snapshot (no AFFSNAP header)");
  }
  Reader header(bytes, 8, path);
  const auto version = header.get<std::uint32_t>("version");
  if (version != kSnapshotVersion) {
    throw InvalidInput(path + ": snapshot version " + std::to_string(version) +
                       ", this build reads version " + std::to_string(kSnapshotVersion));
  }
  header.get<std::uint32_t>("reserved");
  const auto payload = header.get<std::uint64_t>("payload size");
  const auto sum = header.get<std::uint64_t>("checksum");
  if (payload != bytes.size() - kHeaderBytes) {
    throw InvalidInput(path + ": truncated or padded: the header says " + std::to_string(payload) +
                       " payload bytes, the file has " + std::to_string(bytes.size() - kHeaderBytes));
  }
  if (payload_checksum(bytes) != sum) throw InvalidInput(path + ": checksum mismatch (the file is corrupt)");

  Reader r(bytes, kHeaderBytes, path);
  Snapshot s;
  s.next_id = r.get<std::uint64_t>("next_id");
  s.saved_at = r.number("saved_at");
  const auto count = r.get<std::uint64_t>("hypothesis count");
  // The smallest hypothesis: id, mean, covariance, four counts, three times, spread, extent.
  constexpr std::size_t kMinBytes = 8 + 7 * 8 + 36 * 8 + 4 * 4 + 3 * 8 + 12 * 8;
  if (count > (bytes.size() - r.at()) / kMinBytes) {
    throw InvalidInput(path + ": hypothesis count " + std::to_string(count) + " does not fit the file");
  }
  s.hypotheses.reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string at = "hypothesis " + std::to_string(i);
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
      throw InvalidInput(path + ": " + at + " (id " + std::to_string(h.id) +
                         ") covariance is not symmetric with a non-negative diagonal");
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
      b.label = r.text(at + " belief label");
      b.source = r.get<std::uint8_t>(at + " belief source");
      b.certainty = r.number(at + " belief certainty");
      const double p = r.number(at + " belief existence");
      if (b.certainty < 0.0 || b.certainty > 1.0 || p < 0.0 || p > 1.0) {
        throw InvalidInput(path + ": " + at + " belief '" + b.label + "': certainty " +
                           std::to_string(b.certainty) + " or existence " + std::to_string(p) +
                           " outside [0, 1]");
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
        throw InvalidInput(path + ": " + at + " sample certainty " + std::to_string(sample.certainty) +
                           " outside [0, 1]");
      }
      for (std::uint32_t e = 0; e < ne; ++e) sample.X_AE.push_back(r.pose(at + " sample end effector"));
      h.samples.push_back(std::move(sample));
    }
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 3; ++c) h.spread(row, c) = r.number(at + " spread");
    if (!h.spread.isApprox(h.spread.transpose(), 1e-9) || h.spread.diagonal().minCoeff() < 0.0) {
      throw InvalidInput(path + ": " + at + " spread is not symmetric with a non-negative diagonal");
    }
    for (int k = 0; k < 3; ++k) h.extent[k] = r.number(at + " extent");
    s.hypotheses.push_back(std::move(h));
  }
  if (!r.done())
    throw InvalidInput(path + ": " + std::to_string(bytes.size() - r.at()) +
                       " bytes after the last hypothesis");
  return s;
}

}  // namespace afford::hypothesis_fusion
