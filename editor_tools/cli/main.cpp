// romface: the editor tools. `romface --help` lists the subcommands; each has its own --help.
#include <csignal>
#include <cstdio>
#include <algorithm>
#include <string>
#include <string_view>

#include "big_alloc.h"
#include "cli_io.h"
#include "command.h"
#include "number_flags.h"
#include "romface/romface.h"
#include "usage_help.h"

namespace romface::cli {

std::vector<RegisteredCommand>& registry() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

Registration::Registration(int order, const char* word, Setup setup) {
  registry().push_back({order, word, std::move(setup)});
}

namespace {

// The command word of a command line: the first argument that is neither a global flag (--sync,
// --threads N, --threads=N) nor its value; empty when another option comes first (--help, a
// typo) or there is none, so that every command is set up for the help or the error.
std::string command_word(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--sync" || arg.rfind("--threads=", 0) == 0) continue;
    if (arg == "--threads") {
      ++i;
      continue;
    }
    if (!arg.empty() && arg[0] == '-') return {};
    return std::string(arg);
  }
  return {};
}

}  // namespace

CLI::App& group_subcommand(CLI::App& app, const std::string& name, const std::string& help) {
  for (CLI::App* existing : app.get_subcommands({}))
    if (existing->get_name() == name) return *existing;
  CLI::App* group = app.add_subcommand(name, help);
  group->require_subcommand(1);
  return *group;
}

CLI::App& mapping_group(CLI::App& app) {
  return group_subcommand(app, "mapping", "Import, check and derive bone mappings");
}

}  // namespace romface::cli

int main(int argc, char** argv) {
  using namespace romface::cli;
  timing_lap("start");
  romface::tools::populate_tool_image();  // big_alloc.h: the code mapped in one call
  romface::tools::tune_tool_heap();       // big_alloc.h: huge pages for the heap's vectors
  // A file size limit (ulimit -f) fails a write with EFBIG, reported and cleaned up like a full
  // disk, instead of killing the process halfway through its outputs.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{
      "romface: clean facial mocap takes, build performance profiles, check mappings "
      "and bake animations for bone-driven faces"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    const uint32_t v = romface_version();
    return "romface " + std::to_string(v >> 16) + "." + std::to_string((v >> 8) & 0xff) + "." +
           std::to_string(v & 0xff);
  });
  bool sync = false;
  app.add_flag("--sync", sync,
               "fsync every output before renaming it into place (durable across a power loss; "
               "costs several ms per file)");
  unsigned threads = 0;
  whole_number(app.add_option("--threads", threads,
                              "Worker threads for cleaning and profiling (default 0: one per "
                              "hardware thread); results do not depend on it"),
               0, 64);
  app.fallthrough();  // --sync and --threads may follow the subcommand
  std::vector<RegisteredCommand> commands = registry();
  const std::string word = command_word(argc, argv);
  if (std::any_of(commands.begin(), commands.end(),
                  [&](const RegisteredCommand& c) { return word == c.word; }))
    commands.erase(std::remove_if(commands.begin(), commands.end(),
                                  [&](const RegisteredCommand& c) { return word != c.word; }),
                   commands.end());
  std::stable_sort(
      commands.begin(), commands.end(),
      [](const RegisteredCommand& a, const RegisteredCommand& b) { return a.order < b.order; });
  std::vector<Command> chosen;
  for (const RegisteredCommand& c : commands) chosen.push_back(c.setup(app));
  timing_lap("set-up");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // "romface: unknown command "inspekt" (did you mean "inspect"?)" and the like (usage_help.h).
    const std::vector<std::string> args(argv + std::min(argc, 1), argv + argc);
    std::fprintf(stderr, "%s\n", usage_error_message(app, args, e).c_str());
    return kExitUsage;
  }
  set_sync_outputs(sync);
  set_thread_count(threads);
  // Run the deepest chosen subcommand's function (e.g. `mapping check`).
  std::string name;
  try {
    for (const Command& c : chosen) {
      if (!c.app || !c.run || !c.app->parsed()) continue;
      name = c.app->get_parent() && c.app->get_parent() != &app
                 ? c.app->get_parent()->get_name() + " " + c.app->get_name()
                 : c.app->get_name();
      return c.run();
    }
  } catch (const DataError& e) {
    std::fprintf(stderr, "romface %s: %s\n", name.c_str(), e.message.c_str());
    return kExitData;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "romface %s: %s\n", name.c_str(), e.message.c_str());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "romface %s: internal error: %s\n", name.c_str(), e.what());
    return kExitData;
  }
  std::fprintf(stderr, "romface: choose a subcommand (see --help)\n");
  return kExitUsage;
}
