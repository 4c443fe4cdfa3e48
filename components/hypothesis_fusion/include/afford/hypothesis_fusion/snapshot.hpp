// Fusion's state on disk, so fused hypotheses survive a restart of the fusion component.
//
// A snapshot is an afford binary file (afford/common/binary_file.hpp: header, checksum,
// write-then-rename) with magic "AFFSNAP\0" and the payload, little-endian:
//   u64 next_id, f64 saved_at (Unix time [s]), u64 count, then per hypothesis
//     u64 id; mean t xyz, q xyzw (7 f64); covariance (36 f64, row-major, tangent [rotation;
//     translation] as PoseUkf); u32 n, n end-effector poses in the action frame (7 f64 each);
//     u32 n, n primitive ids (u32); u32 n, n beliefs (u32 length + label bytes, u8 source,
//     f64 certainty, f64 existence p_E, u32 observation_count, u32 streams); first_seen,
//     last_seen, last_update (f64); u32 n, n samples (f64 certainty, one pose per end effector);
//     spread (9 f64, row-major), extent (3 f64).
// Every read checks the container, then every value (finite numbers, unit quaternions, a
// symmetric covariance, counts that fit the bytes left).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afford/hypothesis_fusion/fusion.hpp"

namespace afford::hypothesis_fusion {

inline constexpr std::uint32_t kSnapshotVersion = 2;

struct Snapshot {
  std::uint64_t next_id = 1;
  double saved_at = 0.0;  // Unix time [s]
  std::vector<Hypothesis> hypotheses;
};

// Writes `fusion`'s hypotheses and next id. Throws InvalidInput naming the file when it cannot.
void save_snapshot(const Fusion& fusion, const std::string& path, double saved_at);

// Reads a snapshot; the hypotheses' filters get `ukf_alpha`. Throws InvalidInput naming the file
// and what is wrong: no such file, not a snapshot, another version, truncated, checksum mismatch,
// or the hypothesis and field whose value is bad.
Snapshot load_snapshot(const std::string& path, double ukf_alpha);

}  // namespace afford::hypothesis_fusion
