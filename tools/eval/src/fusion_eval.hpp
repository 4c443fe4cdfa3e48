// `afford_eval fusion`: hypothesis fusion against ground truth (a simulated moving-camera
// sequence) and on the real grabber frames (perception, hierarchy and patches, then fusion).
#pragma once

#include <string>

namespace afford::eval {

struct FusionEvalOptions {
  int seeds = 10;   // synthetic: runs averaged
  int frames = 40;  // synthetic: frames per run; the removed object goes at frames / 2
};

// Last line: one JSON object (single_frame_pos_err_mm, fused_pos_err_mm, single_frame_rot_err_deg,
// fused_rot_err_deg, removed_object_frames_to_vanish, id_switches, ...). Returns the exit code.
int evaluate_fusion_synthetic(const FusionEvalOptions& options);
// The organized PCDs of `dir` in name order as consecutive frames at 30 Hz; last line one JSON
// object (hypotheses per frame, ids kept, pose jitter).
int evaluate_fusion_sequence(const std::string& dir, const FusionEvalOptions& options);

}  // namespace afford::eval
