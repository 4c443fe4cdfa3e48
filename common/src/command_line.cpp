#include "afford/common/command_line.hpp"

#include <CLI/CLI.hpp>

namespace afford::cli {

Option* Option::expected(int count) {
  option_->expected(count);
  return this;
}

Option* Option::expected(int min, int max) {
  option_->expected(min, max);
  return this;
}

Option* Option::required() {
  option_->required();
  return this;
}

Option* Option::capture_default_str() {
  option_->capture_default_str();
  return this;
}

Option* Option::excludes(const std::string& other_option) {
  option_->excludes(other_option);
  return this;
}

App::App(const std::string& description)
    : owned_(std::make_unique<CLI::App>(description)), app_(owned_.get()) {}

App::App(CLI::App* subcommand) : app_(subcommand) {}

App::~App() = default;

Option* App::keep(CLI::Option* option) {
  options_.push_back(std::make_unique<Option>(option));
  return options_.back().get();
}

template <typename T>
Option* App::add_option(const std::string& name, T& value, const std::string& description) {
  return keep(app_->add_option(name, value, description));
}

Option* App::add_flag(const std::string& name, bool& value, const std::string& description) {
  return keep(app_->add_flag(name, value, description));
}

App* App::add_subcommand(const std::string& name, const std::string& description) {
  subcommands_.push_back(std::unique_ptr<App>(new App(app_->add_subcommand(name, description))));
  return subcommands_.back().get();
}

void App::require_subcommand(int count) { app_->require_subcommand(count); }

void App::require_subcommand(int min, int max) {
  app_->require_subcommand(static_cast<std::size_t>(min), static_cast<std::size_t>(max));
}

App* App::fallthrough() {
  app_->fallthrough();
  return this;
}

std::size_t App::count(const std::string& option_name) const { return app_->count(option_name); }

bool App::parsed() const { return app_->parsed(); }

std::optional<int> App::parse(int argc, char** argv) {
  try {
    app_->parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app_->exit(e);
  }
  return std::nullopt;
}

#define AFFORD_CLI_OPTION_TYPE(T) \
  template Option* App::add_option<T>(const std::string&, T&, const std::string&);
AFFORD_CLI_OPTION_TYPE(std::string)
AFFORD_CLI_OPTION_TYPE(bool)
AFFORD_CLI_OPTION_TYPE(int)
AFFORD_CLI_OPTION_TYPE(unsigned)
AFFORD_CLI_OPTION_TYPE(long)
AFFORD_CLI_OPTION_TYPE(unsigned long)
AFFORD_CLI_OPTION_TYPE(long long)
AFFORD_CLI_OPTION_TYPE(unsigned long long)
AFFORD_CLI_OPTION_TYPE(std::int16_t)
AFFORD_CLI_OPTION_TYPE(std::uint16_t)
AFFORD_CLI_OPTION_TYPE(float)
AFFORD_CLI_OPTION_TYPE(double)
AFFORD_CLI_OPTION_TYPE(std::optional<double>)
AFFORD_CLI_OPTION_TYPE(std::vector<std::string>)
AFFORD_CLI_OPTION_TYPE(std::vector<int>)
AFFORD_CLI_OPTION_TYPE(std::vector<float>)
AFFORD_CLI_OPTION_TYPE(std::vector<double>)
#undef AFFORD_CLI_OPTION_TYPE

std::string config_argument(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "-c" || arg == "--config") && i + 1 < argc) return argv[i + 1];
    if (arg.rfind("--config=", 0) == 0) return arg.substr(9);
  }
  return "";
}

}  // namespace afford::cli
