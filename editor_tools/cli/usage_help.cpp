#include "usage_help.h"

#include <algorithm>
#include <cctype>

#include "mapping_json.h"  // did_you_mean, in_quotes: the runtime's suggestion rule

namespace romface::cli {
namespace {

using pipeline::did_you_mean;
using pipeline::in_quotes;

// A command that only holds commands (`romface`, `romface mapping`): no arguments of its own.
bool is_group(const CLI::App& app) {
  return !app.get_subcommands([](const CLI::App*) { return true; }).empty() &&
         app.get_options([](const CLI::Option* o) { return o->get_positional(); }).empty();
}

CLI::App* find_command(CLI::App& app, const std::string& name) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    if (sub->get_name() == name) return sub;
  return nullptr;
}

std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

// The option `name` ("--json", "-o") of `app` or of a command above it (their options may follow
// the command: fallthrough).
const CLI::Option* find_option(const CLI::App* app, const std::string& name) {
  for (; app; app = app->get_parent())
    if (const CLI::Option* option = app->get_option_no_throw(name)) return option;
  return nullptr;
}

// "--json", "-o", ... of `app` and the commands above it.
std::vector<std::string> option_names(const CLI::App* app) {
  std::vector<std::string> names;
  for (; app; app = app->get_parent())
    for (const CLI::Option* option : app->get_options()) {
      for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
      for (const std::string& name : option->get_snames()) names.push_back("-" + name);
    }
  return names;
}

// How many of the following arguments `option` takes as its values (CLI11's minimum: a flag 0).
std::size_t value_count(const CLI::Option& option) {
  if (option.get_items_expected_max() == 0) return 0;
  return std::size_t(
      std::max(1, std::min(option.get_type_size_min(), option.get_items_expected_min())));
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

std::string unknown_command(const CLI::App& group, const std::string& name) {
  const std::vector<std::string> names = command_names(group);
  const std::string suggestion = did_you_mean(name, names);
  return "unknown command " + in_quotes(name) +
         (suggestion.empty() ? " (the commands: " + joined(names) + ")" : suggestion);
}

std::string unknown_option(const CLI::App& command, const std::string& command_name,
                           const std::string& name) {
  const std::string suggestion = did_you_mean(name, option_names(&command));
  return "unknown option " + in_quotes(name) +
         (suggestion.empty() ? " (see " + command_name + " --help)" : suggestion);
}

}  // namespace

UsageDiagnosis diagnose_usage(CLI::App& app, const std::vector<std::string>& args) {
  UsageDiagnosis d{"romface", &app, ""};
  CLI::App*& at = d.app;
  bool options_ended = false;
  for (std::size_t i = 0; i < args.size() && d.problem.empty(); ++i) {
    const std::string& arg = args[i];
    if (!options_ended && arg == "--") {
      options_ended = true;
    } else if (!options_ended && arg.size() > 1 && arg[0] == '-') {
      const bool long_name = arg.compare(0, 2, "--") == 0;
      const std::string name = long_name ? arg.substr(0, arg.find('=')) : arg.substr(0, 2);
      const CLI::Option* option = find_option(at, name);
      if (option && arg.size() == name.size()) i += value_count(*option);     // "-o OUT"
      else if (!option && !std::isdigit(static_cast<unsigned char>(arg[1])))  // "-5" is a value
        d.problem = unknown_option(*at, d.command, name);
    } else if (CLI::App* command = options_ended ? nullptr : find_command(*at, arg)) {
      at = command;
      d.command += " " + arg;
    } else if (is_group(*at)) {
      d.problem = unknown_command(*at, arg);
    }
  }
  return d;
}

std::string usage_error_message(CLI::App& app, const std::vector<std::string>& args,
                                const CLI::ParseError& error) {
  const UsageDiagnosis d = diagnose_usage(app, args);
  if (!d.problem.empty()) return d.command + ": " + d.problem;
  const std::string help = " (see " + d.command + " --help)";
  if (is_group(*d.app) && error.get_name() == "RequiredError")
    return d.command + ": give a command: " + joined(command_names(*d.app)) + help;
  return d.command + ": " + error.what() + help;
}

}  // namespace romface::cli
