// The model tools of afford_demonstration_learning (train, synthesize) as functions of the core,
// so the executable only parses options and a test or another tool can call them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afford/demonstration_learning/model.hpp"

namespace afford::demonstration_learning {

// Reads every demonstration file (a malformed line is logged and skipped), trains the model
// (logging each chain's progress every 10 %) and writes it to `out_path` (JSON). Throws
// InvalidInput naming the file when one cannot be read or written.
Model train_model_files(const std::vector<std::string>& demonstration_files, const ModelParams& params,
                        const std::string& out_path);

// Writes the training demonstrations of the synthetic grasping world of `seed` (afford_eval
// demonstration's) to `out_path`, one line each under a header comment; returns how many.
std::size_t write_synthetic_demonstrations(const std::string& out_path, std::uint64_t seed);

}  // namespace afford::demonstration_learning
