// The subcommand registry: every cmd_*.cpp adds its subcommand to the CLI11 app from a static
// Registration, so subcommands live in their own files and main.cpp never changes.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "errors.h"  // ExitCode, DataError, UsageError

namespace romface::cli {

// The offline stages (editor_tools/pipeline) by their names: cli/ is their callers.
using namespace romface::pipeline;

// What a subcommand's setup returns: its (leaf) CLI11 app and the function to run when it was
// chosen, returning the exit code.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// A subcommand adds itself to `app` (app.add_subcommand(...), or under a group such as
// `mapping` via group_subcommand()) and returns its Command.
using Setup = std::function<Command(CLI::App& app)>;

// The group subcommand `name` (e.g. "mapping"), created on first use.
CLI::App& group_subcommand(CLI::App& app, const std::string& name, const std::string& help);
// The `mapping` group (import, check, limits, attach, suggest), with its one description.
CLI::App& mapping_group(CLI::App& app);

// order: position in --help (10, 20, ...); word: the top-level command word the setup adds
// ("profile", or "mapping" for a command in that group). A command line naming a known word
// sets up only that word's commands (CLI11's set-up of all of them costs ~0.6 ms per run).
struct Registration {
  Registration(int order, const char* word, Setup setup);
};

struct RegisteredCommand {
  int order;
  const char* word;
  Setup setup;
};
std::vector<RegisteredCommand>& registry();

}  // namespace romface::cli
