#pragma once
// The command-line conventions every program shares: a parse error exits 2 with
// "<program>: error: ..." and a pointer to --help, as every other error does; --version; the
// defaults shown in --help; values checked by their rules (parameter/rule.hpp), in the words the
// files use.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coop/core/parameter/rule.hpp"
#include "coop/middleware/fastdds_compat.hpp"

namespace coop::programs {

/// The project's version, from CMake's project().
inline const char* version() {
  return COOP_VERSION;
}

/// Sets what every program's command line has; call before adding options.
inline void commonOptions(CLI::App& app, const char* program) {
  app.set_version_flag("--version", std::string(program) + " " + version() + " (Fast DDS " +
                                        dds::compat::versionText() + ")");
  app.option_defaults()->always_capture_default();
}

/// A list option starts empty; --help would show that as "=[]", which is no default.
inline void hideEmptyListDefaults(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_default_str() == "[]") {
      option->default_str("");
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    hideEmptyListDefaults(*sub);
  }
}

/// Parses; returns the exit code when the program should stop here (help, version: 0; a
/// parse error: 2, with the error on stderr), or nothing to go on.
inline std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* program) {
  hideEmptyListDefaults(app);
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help and --version print and end well
      return app.exit(e);
    }
    // The usage line of the subcommand the error is in (the last one given), else the program's.
    const std::vector<CLI::App*> given = app.get_subcommands();
    const CLI::App* where = given.empty() ? &app : given.back();
    const std::string name =
        given.empty() ? std::string(program) : std::string(program) + " " + where->get_name();
    // CLI11 checks required arguments before it looks at unknown ones, so `run --bogus` would
    // say only that the scenario is missing: the argument it could not place says more.
    std::string message = e.what();
    const std::vector<std::string> unplaced = app.remaining(true);  // subcommands' too
    if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && !unplaced.empty()) {
      message = "The following argument was not expected: " + unplaced.front();
    }
    auto formatter = std::make_shared<CLI::Formatter>();
    std::fprintf(stderr, "%s: error: %s\n%sSee '%s --help'.\n", program, message.c_str(),
                 formatter->make_usage(where, name).c_str(), name.c_str());
    return 2;
  }
}

/// "--step-timeout: must be in (0, 3600] s, found '-1'": an option's value refused by its rule,
/// in the words a scenario or an experiment file would use for it.
inline CLI::Validator checkedBy(const parameter::Rule& rule) {
  return CLI::Validator(
      [rule](std::string& input) { return parameter::check(rule, input).problem; },
      // After the option's type in --help: "FLOAT:(0, 3600] s", "INT:[0, 232]", "TEXT:{a, b}".
      rule.kind == parameter::Kind::kWord ? "{" + rule.allowed() + "}"
                                          : rule.range.text(rule.unit));
}

}  // namespace coop::programs
