// YAML into parameter structs: defaults kept, values read, unknown keys and wrong types
// reported with file, line and column, printing reads back to the same values.
#include <gtest/gtest.h>

#include <fstream>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"

using afford::InvalidInput;
using afford::config::load_yaml_string;

namespace {

struct Inner {
  double gain = 2.0;
  std::vector<std::string> names{"a"};
  template <class V>
  void visit(V& v) {
    v("gain", gain, "a gain");
    v("names", names, "some names");
  }
};

struct Params {
  int count = 3;
  unsigned limit = 7;
  std::uint64_t seed = 11;
  double rate = 10.0;
  bool loop = true;
  std::string scene = "table";
  std::vector<double> values{1.0, 2.0};
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Inner inner;
  template <class V>
  void visit(V& v) {
    v("count", count, "an int");
    v("limit", limit, "an unsigned");
    v("seed", seed, "a 64-bit seed");
    v("rate", rate, "rate [Hz]");
    v("loop", loop, "a flag");
    v("scene", scene, "a name");
    v("values", values, "numbers");
    v("up", up, "a vector");
    v("inner", inner, "nested");
  }
};

std::string error_of(const std::string& yaml) {
  Params p;
  try {
    load_yaml_string(yaml, "params.yaml", p);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, ReadsValuesAndKeepsDefaults) {
  Params p;
  load_yaml_string("rate: 30\nscene: valve\nup: [0, 1, 0]\ninner:\n  gain: 0.5\n", "params.yaml", p);
  EXPECT_DOUBLE_EQ(p.rate, 30.0);
  EXPECT_EQ(p.scene, "valve");
  EXPECT_TRUE(p.up.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(p.inner.gain, 0.5);
  EXPECT_EQ(p.inner.names, std::vector<std::string>{"a"});  // untouched default
  EXPECT_EQ(p.count, 3);
  EXPECT_TRUE(p.loop);
}

TEST(Config, EmptyFileKeepsEverything) {
  Params p;
  load_yaml_string("", "empty.yaml", p);
  EXPECT_EQ(p.count, 3);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of("rate: 30\nrat_hz: 5\n");
  EXPECT_NE(e.find("params.yaml:2:1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'rat_hz'"), std::string::npos) << e;
}

TEST(Config, UnknownNestedKeyIsQualified) {
  const std::string e = error_of("inner:\n  gian: 1\n");
  EXPECT_NE(e.find("params.yaml:2:3"), std::string::npos) << e;
  EXPECT_NE(e.find("'inner.gian'"), std::string::npos) << e;
}

TEST(Config, WrongTypesNameKeyValueAndLine) {
  std::string e = error_of("count: 3\nrate: fast\n");
  EXPECT_NE(e.find("params.yaml:2:7"), std::string::npos) << e;
  EXPECT_NE(e.find("key 'rate': expected a number, got 'fast'"), std::string::npos) << e;
  e = error_of("count: 2.5\n");
  EXPECT_NE(e.find("key 'count': expected an integer, got '2.5'"), std::string::npos) << e;
  e = error_of("limit: -1\n");
  EXPECT_NE(e.find("non-negative"), std::string::npos) << e;
  e = error_of("loop: maybe\n");
  EXPECT_NE(e.find("true or false"), std::string::npos) << e;
  e = error_of("values: 3\n");
  EXPECT_NE(e.find("expected a sequence of numbers"), std::string::npos) << e;
  e = error_of("values: [1, x]\n");
  EXPECT_NE(e.find("'values[1]'"), std::string::npos) << e;
  e = error_of("up: [1, 2]\n");
  EXPECT_NE(e.find("expected 3 numbers"), std::string::npos) << e;
  e = error_of("inner: 5\n");
  EXPECT_NE(e.find("key 'inner': expected a map"), std::string::npos) << e;
}

TEST(Config, SyntaxErrorNamesLine) {
  const std::string e = error_of("rate: 30\nscene: [unclosed\n");
  EXPECT_NE(e.find("params.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(Config, TopLevelMustBeAMap) {
  EXPECT_NE(error_of("- 1\n- 2\n").find("expected a map"), std::string::npos);
}

TEST(Config, PrintedYamlReadsBackToTheSameValues) {
  Params p;
  p.rate = 0.1 + 0.2;  // not exactly representable: printing must keep every digit
  p.scene = "with \"quotes\" and: colon";
  p.values = {1e-9, -3.25};
  p.inner.names = {"x", "y z"};
  p.seed = 18446744073709551615ull;
  const std::string text = afford::config::to_yaml(p);
  Params q;
  q.rate = 0;
  q.scene = "";
  load_yaml_string(text, "printed", q);
  EXPECT_EQ(q.rate, p.rate) << text;
  EXPECT_EQ(q.scene, p.scene);
  EXPECT_EQ(q.values, p.values);
  EXPECT_EQ(q.inner.names, p.inner.names);
  EXPECT_EQ(q.seed, p.seed);
  EXPECT_NE(text.find("# rate [Hz]"), std::string::npos);
}

TEST(Config, MissingFileIsNamed) {
  Params p;
  try {
    afford::config::load_yaml_file("/nonexistent/params.yaml", p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/params.yaml"), std::string::npos);
  }
}
