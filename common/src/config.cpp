#include "afford/common/config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "afford/common/error.hpp"

namespace afford::config {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot open file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InvalidInput(path + ": read error");
  return text.str();
}

namespace {

std::string where(const std::string& source, const YAML::Mark& mark) {
  // yaml-cpp counts lines and columns from 0; editors count from 1.
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a map";
  return "null";
}

}  // namespace

struct YamlLoader::Impl {
  struct Level {
    YAML::Node node;
    std::string path;  // dotted key path, for messages
    std::set<std::string> consumed;
  };
  std::string source;
  std::vector<Level> stack;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& what) {
    throw InvalidInput(where(source, node.Mark()) + ": key '" + qualified(key) + "': " + what);
  }
  std::string qualified(const std::string& key) const {
    return stack.back().path.empty() ? key : stack.back().path + "." + key;
  }
  // The node for `key` in the current map, or an undefined node when the key is absent.
  YAML::Node find(const char* key) {
    Level& level = stack.back();
    if (!level.node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    level.consumed.insert(key);
    for (auto it = level.node.begin(); it != level.node.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }

  template <class T>
  void scalar(const char* key, T& value, const char* expected) {
    const YAML::Node node = find(key);
    if (!node.IsDefined()) return;
    if (!node.IsScalar()) fail(node, key, std::string("expected ") + expected + ", got " + describe(node));
    try {
      value = node.as<T>();
    } catch (const YAML::Exception&) {
      fail(node, key, std::string("expected ") + expected + ", got " + describe(node));
    }
  }

  template <class T>
  void sequence(const char* key, std::vector<T>& value, const char* expected) {
    const YAML::Node node = find(key);
    if (!node.IsDefined()) return;
    if (!node.IsSequence()) {
      fail(node, key, std::string("expected a sequence of ") + expected + ", got " + describe(node));
    }
    std::vector<T> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node item = node[i];
      try {
        if (!item.IsScalar()) throw YAML::Exception(item.Mark(), "not a scalar");
        out.push_back(item.as<T>());
      } catch (const YAML::Exception&) {
        fail(item, key + std::string("[") + std::to_string(i) + "]",
             std::string("expected ") + expected + ", got " + describe(item));
      }
    }
    value = std::move(out);
  }
};

YamlLoader::YamlLoader(const std::string& text, const std::string& source) : impl_(std::make_unique<Impl>()) {
  impl_->source = source;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InvalidInput(where(source, e.mark) + ": YAML syntax error: " + e.msg);
  }
  if (root.IsNull() || !root.IsDefined()) root = YAML::Node(YAML::NodeType::Map);  // empty file
  if (!root.IsMap()) {
    throw InvalidInput(where(source, root.Mark()) + ": expected a map of parameters at the top level, got " +
                       describe(root));
  }
  impl_->stack.push_back({root, "", {}});
}

YamlLoader::~YamlLoader() = default;

void YamlLoader::operator()(const char* key, bool& value, const char*) {
  impl_->scalar(key, value, "true or false");
}
void YamlLoader::operator()(const char* key, int& value, const char*) {
  impl_->scalar(key, value, "an integer");
}
void YamlLoader::operator()(const char* key, unsigned& value, const char*) {
  // yaml-cpp parses "-1" into an unsigned by wrapping around; refuse negatives explicitly.
  const YAML::Node node = impl_->find(key);
  if (!node.IsDefined()) return;
  if (node.IsScalar() && !node.Scalar().empty() && node.Scalar()[0] == '-') {
    impl_->fail(node, key, "expected a non-negative integer, got " + describe(node));
  }
  impl_->scalar(key, value, "a non-negative integer");
}
void YamlLoader::operator()(const char* key, std::uint64_t& value, const char*) {
  const YAML::Node node = impl_->find(key);
  if (!node.IsDefined()) return;
  if (node.IsScalar() && !node.Scalar().empty() && node.Scalar()[0] == '-') {
    impl_->fail(node, key, "expected a non-negative integer, got " + describe(node));
  }
  impl_->scalar(key, value, "a non-negative integer");
}
void YamlLoader::operator()(const char* key, double& value, const char*) {
  impl_->scalar(key, value, "a number");
}
void YamlLoader::operator()(const char* key, std::string& value, const char*) {
  impl_->scalar(key, value, "a string");
}
void YamlLoader::operator()(const char* key, std::vector<double>& value, const char*) {
  impl_->sequence(key, value, "numbers");
}
void YamlLoader::operator()(const char* key, std::vector<std::string>& value, const char*) {
  impl_->sequence(key, value, "strings");
}
void YamlLoader::operator()(const char* key, Eigen::Vector3d& value, const char*) {
  const YAML::Node node = impl_->find(key);
  if (!node.IsDefined()) return;
  std::vector<double> items;
  impl_->stack.back().consumed.erase(key);  // sequence() marks it again
  impl_->sequence(key, items, "numbers");
  if (items.size() != 3) {
    impl_->fail(node, key, "expected 3 numbers [x, y, z], got " + std::to_string(items.size()));
  }
  value = Eigen::Vector3d(items[0], items[1], items[2]);
}

bool YamlLoader::enter(const char* key) {
  const YAML::Node node = impl_->find(key);
  if (!node.IsDefined() || node.IsNull()) return false;
  if (!node.IsMap()) impl_->fail(node, key, "expected a map, got " + describe(node));
  impl_->stack.push_back({node, impl_->qualified(key), {}});
  return true;
}

void YamlLoader::leave() {
  check_unknown_keys();
  impl_->stack.pop_back();
}

void YamlLoader::check_unknown_keys() {
  const Impl::Level& level = impl_->stack.back();
  for (auto it = level.node.begin(); it != level.node.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : describe(it->first);
    if (level.consumed.count(key) == 0) {
      std::string known;
      for (const auto& k : level.consumed) known += (known.empty() ? "" : ", ") + k;
      throw InvalidInput(where(impl_->source, it->first.Mark()) + ": unknown key '" + impl_->qualified(key) +
                         "' (known keys: " + known + ")");
    }
  }
}

// ---- printing ----

namespace {
std::string format_double(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  std::string s = out.str();
  // Keep a decimal point so the value reads back as a number of the same kind.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
std::string quote(const std::string& s) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << s;
  return e.c_str();
}
}  // namespace

void YamlPrinter::line(const char* key, const std::string& value, const char* doc) {
  text_ += std::string(indent_, ' ') + key + ":";
  if (!value.empty()) text_ += " " + value;
  if (doc != nullptr && doc[0] != '\0') text_ += "  # " + std::string(doc);
  text_ += "\n";
}

void YamlPrinter::operator()(const char* key, const bool& v, const char* doc) {
  line(key, v ? "true" : "false", doc);
}
void YamlPrinter::operator()(const char* key, const int& v, const char* doc) {
  line(key, std::to_string(v), doc);
}
void YamlPrinter::operator()(const char* key, const unsigned& v, const char* doc) {
  line(key, std::to_string(v), doc);
}
void YamlPrinter::operator()(const char* key, const std::uint64_t& v, const char* doc) {
  line(key, std::to_string(v), doc);
}
void YamlPrinter::operator()(const char* key, const double& v, const char* doc) {
  line(key, format_double(v), doc);
}
void YamlPrinter::operator()(const char* key, const std::string& v, const char* doc) {
  line(key, quote(v), doc);
}
void YamlPrinter::operator()(const char* key, const std::vector<double>& v, const char* doc) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_double(v[i]);
  line(key, s + "]", doc);
}
void YamlPrinter::operator()(const char* key, const std::vector<std::string>& v, const char* doc) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + quote(v[i]);
  line(key, s + "]", doc);
}
void YamlPrinter::operator()(const char* key, const Eigen::Vector3d& v, const char* doc) {
  line(key, "[" + format_double(v.x()) + ", " + format_double(v.y()) + ", " + format_double(v.z()) + "]",
       doc);
}

}  // namespace afford::config
