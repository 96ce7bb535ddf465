// What `romface` says when its command line does not parse. The arguments are walked as CLI11
// reads them (commands, then options with their values) to find how far they reached and the
// first unknown command or option, which is named with a "did you mean" by the runtime's
// rule (romface_suggest_name, through tools::closest_name), so the tools and the library suggest
// alike:
//
//   romface: unknown command "inspekt" (did you mean "inspect"?)
//   romface mapping: unknown command "chek" (did you mean "check"?)
//   romface inspect: unknown option "--jsn" (did you mean "--json"?)
//
// Everything else CLI11 found keeps CLI11's words, prefixed the same way and pointing at --help.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace romface::cli {

struct UsageDiagnosis {
  std::string command;  // as far as the arguments reached: "romface", "romface mapping check"
  CLI::App* app;        // that command
  std::string problem;  // an unknown command or option, worded as above; "" if none
};

// Walks `args` (argv without the program name) through `app`'s commands and options.
UsageDiagnosis diagnose_usage(CLI::App& app, const std::vector<std::string>& args);

// The whole message for a CLI11 parse error `error` (one line, no newline):
// "<command>: <problem>", or "<command>: <CLI11's message> (see <command> --help)"; a group
// (`romface`, `romface mapping`) given no command lists its commands.
std::string usage_error_message(CLI::App& app, const std::vector<std::string>& args,
                                const CLI::ParseError& error);

}  // namespace romface::cli
