// Parameter structs loaded from YAML and printable (DESIGN.md style rule 5).
//
// A parameter struct is a plain struct with defaults and one member template that names
// every field once:
//
//   struct Params {
//     double rate_hz = 10.0;
//     template <class Visitor> void visit(Visitor& v) { v("rate_hz", rate_hz, "publish rate [Hz]"); }
//   };
//
// load_yaml_file() fills it (keys it does not set keep their defaults), reporting unknown keys
// and wrong types with file, line and column; to_yaml() prints it with the docs as comments.
// Nested parameter structs (anything with visit()) become nested YAML maps.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace afford::config {

namespace detail {
// visit() is a template, so probing with int& instead of a real visitor only checks that a
// member named visit exists; a struct is either a parameter struct or a scalar.
template <class T, class = void>
struct IsParamStruct : std::false_type {};
template <class T>
struct IsParamStruct<T, std::void_t<decltype(&T::template visit<int>)>> : std::true_type {};
}  // namespace detail

// Reads values from one YAML map into a parameter struct. Use through load_yaml_*().
class YamlLoader {
 public:
  // `source` names the file (or "<string>") in error messages.
  YamlLoader(const std::string& text, const std::string& source);
  ~YamlLoader();
  YamlLoader(const YamlLoader&) = delete;
  YamlLoader& operator=(const YamlLoader&) = delete;

  void operator()(const char* key, bool& value, const char* doc);
  void operator()(const char* key, int& value, const char* doc);
  void operator()(const char* key, unsigned& value, const char* doc);
  void operator()(const char* key, std::uint64_t& value, const char* doc);
  void operator()(const char* key, double& value, const char* doc);
  void operator()(const char* key, std::string& value, const char* doc);
  void operator()(const char* key, std::vector<double>& value, const char* doc);
  void operator()(const char* key, std::vector<std::string>& value, const char* doc);
  void operator()(const char* key, Eigen::Vector3d& value, const char* doc);

  template <class Nested, std::enable_if_t<detail::IsParamStruct<Nested>::value, int> = 0>
  void operator()(const char* key, Nested& value, const char* /*doc*/) {
    if (enter(key)) {
      value.visit(*this);
      leave();
    }
  }

  // Throws InvalidInput naming every key of the current map that no field consumed.
  void check_unknown_keys();

 private:
  bool enter(const char* key);
  void leave();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a parameter struct as YAML, one `key: value  # doc` line per field.
class YamlPrinter {
 public:
  void operator()(const char* key, const bool& value, const char* doc);
  void operator()(const char* key, const int& value, const char* doc);
  void operator()(const char* key, const unsigned& value, const char* doc);
  void operator()(const char* key, const std::uint64_t& value, const char* doc);
  void operator()(const char* key, const double& value, const char* doc);
  void operator()(const char* key, const std::string& value, const char* doc);
  void operator()(const char* key, const std::vector<double>& value, const char* doc);
  void operator()(const char* key, const std::vector<std::string>& value, const char* doc);
  void operator()(const char* key, const Eigen::Vector3d& value, const char* doc);

  template <class Nested, std::enable_if_t<detail::IsParamStruct<Nested>::value, int> = 0>
  void operator()(const char* key, const Nested& value, const char* doc) {
    line(key, "", doc);
    indent_ += 2;
    const_cast<Nested&>(value).visit(*this);  // visit() only reads through a printer
    indent_ -= 2;
  }

  const std::string& text() const { return text_; }

 private:
  void line(const char* key, const std::string& value, const char* doc);
  std::string text_;
  int indent_ = 0;
};

// Loads `path` over the defaults in `params`. Throws InvalidInput naming file, line and key.
template <class Params>
void load_yaml_file(const std::string& path, Params& params);

std::string read_text_file(const std::string& path);

template <class Params>
void load_yaml_string(const std::string& text, const std::string& source, Params& params) {
  YamlLoader loader(text, source);
  params.visit(loader);
  loader.check_unknown_keys();
}

template <class Params>
void load_yaml_file(const std::string& path, Params& params) {
  load_yaml_string(read_text_file(path), path, params);
}

template <class Params>
std::string to_yaml(const Params& params) {
  YamlPrinter printer;
  const_cast<Params&>(params).visit(printer);
  return printer.text();
}

}  // namespace afford::config
