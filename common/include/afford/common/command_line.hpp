// Command-line parsing for afford's executables: a narrow interface over CLI11. CLI11 is a
// header-only library whose App header costs about 7 s of compile time in every translation unit
// that includes it; behind this interface only command_line.cpp pays it.
//
// The names and the behaviour are CLI11's (options "-s,--long", positionals without a dash,
// subcommands, --help, errors and exit codes), restricted to what the executables use.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace afford::cli {

// One option of an App; the App owns it. Each setter returns the option for chaining.
class Option {
 public:
  explicit Option(CLI::Option* option) : option_(option) {}
  Option* expected(int count);         // exactly `count` values
  Option* expected(int min, int max);  // between `min` and `max` values
  Option* required();
  Option* capture_default_str();  // --help shows the variable's value at definition
  Option* excludes(const std::string& other_option);

 private:
  CLI::Option* option_;
};

class App {
 public:
  explicit App(const std::string& description);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // Binds `value` to the option `name` ("-s,--long" or a positional "name"). T is one of the types
  // instantiated in command_line.cpp: std::string, bool, the integer types, float, double, and
  // std::optional<double>, std::vector of std::string, int, float or double.
  template <typename T>
  Option* add_option(const std::string& name, T& value, const std::string& description = "");
  Option* add_flag(const std::string& name, bool& value, const std::string& description = "");
  App* add_subcommand(const std::string& name, const std::string& description = "");

  void require_subcommand(int count);  // exactly `count` (0: any number)
  void require_subcommand(int min, int max);
  App* fallthrough();  // options of the parent accepted after this subcommand

  std::size_t count(const std::string& option_name) const;  // times the option was given
  bool parsed() const;                                      // this (sub)command was on the command line
  explicit operator bool() const { return parsed(); }

  // Parses argv. On --help, or on an error (printed with the usage hint), returns the exit code
  // the process should end with (0 for --help); returns nothing when the program should go on.
  std::optional<int> parse(int argc, char** argv);

 private:
  explicit App(CLI::App* subcommand);
  std::unique_ptr<CLI::App> owned_;
  CLI::App* app_;
  std::vector<std::unique_ptr<App>> subcommands_;
  std::vector<std::unique_ptr<Option>> options_;
  Option* keep(CLI::Option* option);
};

// The value of -c/--config FILE (or --config=FILE) in argv, or "": what a main loads before it
// parses the rest, so that the command line's options override the file's.
std::string config_argument(int argc, char** argv);

}  // namespace afford::cli
