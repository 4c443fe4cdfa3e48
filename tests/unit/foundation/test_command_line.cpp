// afford::cli, the command-line interface of every executable: values reach their variables,
// counts and arities are enforced, subcommands report which one ran, and --help or a bad command
// line ends the program with CLI11's exit codes instead of going on.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "afford/common/command_line.hpp"

namespace {

// argv as main() receives it, from string literals.
struct Argv {
  explicit Argv(std::vector<std::string> args) : strings(std::move(args)) {
    for (auto& s : strings) pointers.push_back(s.data());
  }
  int argc() const { return static_cast<int>(pointers.size()); }
  char** argv() { return pointers.data(); }
  std::vector<std::string> strings;
  std::vector<char*> pointers;
};

TEST(CommandLine, ValuesOfEveryBoundTypeReachTheirVariables) {
  afford::cli::App app{"test"};
  std::string name = "default";
  int level = 0;
  std::uint64_t count = 0;
  double threshold = 0.5;
  bool flag = false;
  std::vector<double> pose;
  std::vector<std::string> files;
  std::optional<double> limit;
  app.add_option("--name", name)->capture_default_str();
  app.add_option("--level", level);
  app.add_option("--count", count);
  app.add_option("--threshold", threshold);
  app.add_flag("--flag", flag);
  app.add_option("--pose", pose)->expected(3);
  app.add_option("--file", files);
  app.add_option("--limit", limit);
  Argv a({"prog", "--name", "x", "--level=-3", "--count", "18446744073709551615", "--threshold", "0.25",
          "--flag", "--pose", "1", "2", "3.5", "--file", "a.pcd", "--file", "b.pcd", "--limit", "2"});
  EXPECT_FALSE(app.parse(a.argc(), a.argv()).has_value());
  EXPECT_EQ(name, "x");
  EXPECT_EQ(level, -3);
  EXPECT_EQ(count, 18446744073709551615ull);
  EXPECT_DOUBLE_EQ(threshold, 0.25);
  EXPECT_TRUE(flag);
  EXPECT_EQ(pose, (std::vector<double>{1.0, 2.0, 3.5}));
  EXPECT_EQ(files, (std::vector<std::string>{"a.pcd", "b.pcd"}));
  ASSERT_TRUE(limit.has_value());
  EXPECT_DOUBLE_EQ(*limit, 2.0);
  EXPECT_EQ(app.count("--file"), 2u);
  EXPECT_EQ(app.count("--name"), 1u);
}

TEST(CommandLine, AbsentOptionsKeepTheirDefaults) {
  afford::cli::App app{"test"};
  double threshold = 0.5;
  app.add_option("--threshold", threshold);
  Argv a({"prog"});
  EXPECT_FALSE(app.parse(a.argc(), a.argv()).has_value());
  EXPECT_DOUBLE_EQ(threshold, 0.5);
  EXPECT_EQ(app.count("--threshold"), 0u);
}

TEST(CommandLine, BadCommandLinesEndWithANonZeroExitCode) {
  const auto exit_code = [](std::vector<std::string> args) {
    afford::cli::App app{"test"};
    std::vector<double> pose;
    int level = 0;
    std::string observe, required;
    app.add_option("--pose", pose)->expected(7);
    app.add_option("--level", level);
    app.add_option("--observe", observe);
    app.add_option("--task", required)->excludes("--observe");
    args.insert(args.begin(), "prog");
    Argv a(args);
    return app.parse(a.argc(), a.argv());
  };
  EXPECT_NE(exit_code({"--pose", "1", "2", "3"}).value_or(0), 0) << "7 values expected, 3 given";
  EXPECT_NE(exit_code({"--level", "high"}).value_or(0), 0) << "not an integer";
  EXPECT_NE(exit_code({"--bogus"}).value_or(0), 0) << "unknown option";
  EXPECT_NE(exit_code({"--task", "G", "--observe", "x"}).value_or(0), 0) << "excluded pair";
  EXPECT_EQ(exit_code({"--help"}), std::optional<int>(0)) << "--help ends the program successfully";
  EXPECT_FALSE(exit_code({"--task", "G"}).has_value());
}

TEST(CommandLine, RequiredOptionsMustBeGiven) {
  afford::cli::App app{"test"};
  std::vector<double> pose;
  app.add_option("pose", pose)->expected(6)->required();
  Argv missing({"prog"});
  EXPECT_NE(app.parse(missing.argc(), missing.argv()).value_or(0), 0);
}

TEST(CommandLine, SubcommandsSayWhichRanAndParentOptionsFallThrough) {
  afford::cli::App app{"test"};
  std::string log_level = "info", map;
  app.add_option("--log-level", log_level);
  app.require_subcommand(0, 1);
  auto* build = app.add_subcommand("build", "b");
  auto* info = app.add_subcommand("info", "i");
  info->add_option("map", map)->required();
  build->fallthrough();
  info->fallthrough();
  Argv a({"prog", "info", "m.bin", "--log-level", "warn"});
  EXPECT_FALSE(app.parse(a.argc(), a.argv()).has_value());
  EXPECT_TRUE(*info);
  EXPECT_FALSE(build->parsed());
  EXPECT_EQ(map, "m.bin");
  EXPECT_EQ(log_level, "warn");
}

TEST(CommandLine, ARequiredSubcommandMustBeGiven) {
  afford::cli::App app{"test"};
  app.require_subcommand(1);
  app.add_subcommand("run", "r");
  Argv a({"prog"});
  EXPECT_NE(app.parse(a.argc(), a.argv()).value_or(0), 0);
}

}  // namespace
