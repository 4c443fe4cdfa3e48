#include "afford/demonstration_learning/demonstrations.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "afford/common/error.hpp"

namespace afford::demonstration_learning {

void validate(Demonstration& d, const std::string& what) {
  require_input(!d.object_id.empty() && d.object_id.find_first_of(" \t\n#") == std::string::npos,
                what + ": object_id must be one word without '#', got '" + d.object_id + "'");
  require_input(d.blob.allFinite() && d.centroid.allFinite() && d.hand_position.allFinite() &&
                    d.hand_orientation.coeffs().allFinite(),
                what + ": a value is not finite");
  require_input(std::abs(d.blob(0, 1) - d.blob(1, 0)) <= 1e-9 * (1.0 + d.blob.cwiseAbs().maxCoeff()),
                what + ": blob_moments is not symmetric (b01 = " + std::to_string(d.blob(0, 1)) +
                    ", b10 = " + std::to_string(d.blob(1, 0)) + ")");
  require_input(
      d.blob(0, 0) > 0 && d.blob.determinant() > 0,
      what + ": blob_moments is not positive definite (det = " + std::to_string(d.blob.determinant()) + ")");
  const double n = d.hand_orientation.norm();
  require_input(std::abs(n - 1.0) <= 1e-3,
                what + ": hand_orientation has norm " + std::to_string(n) + ", not 1");
  d.hand_orientation.normalize();
}

bool parse_demonstration(const std::string& line, Demonstration& out, std::string& error) {
  error.clear();
  const std::string text = line.substr(0, line.find('#'));
  std::istringstream in(text);
  std::string id;
  if (!(in >> id)) return false;  // blank or comment
  double v[14];
  static const char* names[14] = {"b00", "b01", "b10", "b11", "cx", "cy", "cz",
                                  "px",  "py",  "pz",  "qx",  "qy", "qz", "qw"};
  for (int i = 0; i < 14; ++i) {
    std::string token;
    if (!(in >> token)) {
      error =
          "expected 15 fields (object_id b00 b01 b10 b11 cx cy cz px py pz qx qy qz qw), the line ends "
          "before " +
          std::string(names[i]);
      return false;
    }
    try {
      std::size_t used = 0;
      v[i] = std::stod(token, &used);
      if (used != token.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      error = std::string(names[i]) + " is not a number: '" + token + "'";
      return false;
    }
  }
  std::string extra;
  if (in >> extra) {
    error = "more than 15 fields (first extra: '" + extra + "')";
    return false;
  }
  Demonstration d;
  d.object_id = id;
  d.blob << v[0], v[1], v[2], v[3];
  d.centroid = Eigen::Vector3d(v[4], v[5], v[6]);
  d.hand_position = Eigen::Vector3d(v[7], v[8], v[9]);
  d.hand_orientation = Eigen::Quaterniond(v[13], v[10], v[11], v[12]);
  try {
    validate(d, "demonstration");
  } catch (const InvalidInput& e) {
    error = e.what();
    return false;
  }
  out = d;
  return true;
}

std::vector<Demonstration> read_demonstrations(const std::string& path, std::vector<LineError>& errors) {
  std::ifstream in(path);
  require_input(in.good(), "cannot open demonstration file '" + path + "'");
  std::vector<Demonstration> out;
  std::string line, error;
  for (int number = 1; std::getline(in, line); ++number) {
    Demonstration d;
    if (parse_demonstration(line, d, error)) {
      out.push_back(d);
    } else if (!error.empty()) {
      errors.push_back({number, path + ":" + std::to_string(number) + ": " + error + "; line skipped"});
    }
  }
  return out;
}

std::string format_demonstration(const Demonstration& d) {
  char text[512];
  const auto& q = d.hand_orientation;
  std::snprintf(text, sizeof(text),
                "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g",
                d.object_id.c_str(), d.blob(0, 0), d.blob(0, 1), d.blob(1, 0), d.blob(1, 1), d.centroid.x(),
                d.centroid.y(), d.centroid.z(), d.hand_position.x(), d.hand_position.y(), d.hand_position.z(),
                q.x(), q.y(), q.z(), q.w());
  return text;
}

}  // namespace afford::demonstration_learning
