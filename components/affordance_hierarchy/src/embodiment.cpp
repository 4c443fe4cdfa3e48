#include "afford/affordance_hierarchy/embodiment.hpp"

#include <cmath>
#include <filesystem>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"

namespace afford::affordance_hierarchy {

void validate(const Embodiment& e) {
  const std::pair<const char*, double> lengths[] = {
      {"hand_length", e.hand_length}, {"hand_breadth", e.hand_breadth},
      {"hand_span", e.hand_span},     {"shoulder_length", e.shoulder()},
      {"lambda1", e.lambda1},         {"lambda2", e.lambda2},
      {"lambda3", e.lambda3},         {"lambda4", e.lambda4},
      {"lambda5", e.lambda5}};
  for (const auto& [field, value] : lengths) {
    require_input(std::isfinite(value) && value > 0.0 && value < 10.0,
                  "embodiment '" + e.name + "': " + field + " must be a length in metres in (0, 10), got " +
                      std::to_string(value));
  }
  require_input(
      e.body_height >= 0.0 && std::isfinite(e.body_height),
      "embodiment '" + e.name + "': body_height must be >= 0, got " + std::to_string(e.body_height));
}

std::string embodiment_directory() { return AFFORD_EMBODIMENT_DIR; }

Embodiment load_embodiment(const std::string& name_or_path, const std::string& directory) {
  namespace fs = std::filesystem;
  fs::path path = name_or_path;
  if (!fs::exists(path)) {
    const fs::path dir = directory.empty() ? fs::path(embodiment_directory()) : fs::path(directory);
    path = dir / (name_or_path + ".yaml");
    if (!fs::exists(path)) {
      std::string known;
      if (fs::is_directory(dir)) {
        for (const auto& entry : fs::directory_iterator(dir)) {
          if (entry.path().extension() == ".yaml")
            known += (known.empty() ? "" : ", ") + entry.path().stem().string();
        }
      }
      throw InvalidInput("embodiment '" + name_or_path + "': neither a file nor one of the shipped ones in " +
                         dir.string() + " (" + known + ")");
    }
  }
  Embodiment e;
  e.name = path.stem().string();
  config::load_yaml_file(path.string(), e);
  try {
    validate(e);
  } catch (const InvalidInput& error) {
    throw InvalidInput(path.string() + ": " + error.what());
  }
  return e;
}

}  // namespace afford::affordance_hierarchy
