// `romface version`: the library and tool version, for bug reports.
#include <cstdio>

#include "command.h"
#include "romface/romface.h"

namespace romface::cli {
namespace {

const Registration registration(900, "version", [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand("version", "Print the romface version");
  return Command{sub, [] {
                   const uint32_t v = romface_version();
                   std::printf("romface %u.%u.%u\n", v >> 16, (v >> 8) & 0xffu, v & 0xffu);
                   return int(kExitOk);
                 }};
});

}  // namespace
}  // namespace romface::cli
