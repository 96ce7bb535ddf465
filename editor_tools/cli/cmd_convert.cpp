// `romface convert IN -o OUT [--decimals N] [reading flags]`: a take from one format to another
// (TRC, C3D, the runtime's .take): the input told apart by content, the output by its extension,
// written atomically. Warnings say what the output format cannot keep (C3D: the times and gaps in
// the frame numbers; (0, 0, 0) samples that a C3D reader takes for missing: the C3D writer's
// warnings, tools::c3d_write_losses, printed by every C3D output).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_io.h"
#include "command.h"
#include "number_flags.h"
#include "output_set.h"
#include "take_flags.h"
#include "take_output.h"

namespace romface::cli {
namespace {

struct ConvertOptions {
  std::string in_path;
  std::string out_path;
  int decimals = 6;
  CLI::Option* decimals_option = nullptr;
  TakeReadFlags reading;
};

int run_convert(const ConvertOptions& o) {
  const tools::TakeFormat format = output_take_format(o.out_path, "-o");
  const std::vector<std::string> inputs{o.in_path};
  refuse_to_overwrite_inputs(o.out_path, inputs);
  if (o.decimals_option && o.decimals_option->count() > 0 && format != tools::TakeFormat::trc)
    throw UsageError{"--decimals is for TRC output; " + o.out_path + " is " +
                     tools::format_name(format)};
  OutputSet outputs(inputs);
  outputs.add(o.out_path);
  tools::Take take = read_take(o.in_path, o.reading);
  timing_lap("parse");
  write_take_output(outputs, o.out_path, take, format, o.decimals, false);
  outputs.commit();
  timing_lap("write");
  std::printf("wrote %s: %s, %zu frames, %zu markers, %g Hz, %s (from %s, %s)\n",
              o.out_path.c_str(), tools::format_name(format), take.frame_count(),
              take.marker_count(), take.data_rate_hz, tools::unit_name(take.units),
              o.in_path.c_str(), tools::format_name(take.format));
  return kExitOk;
}

const Registration registration(15, "convert", [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "convert",
      "Convert a take between TRC, C3D and the runtime's .take (the input's format from "
      "its content, the output's from its extension)");
  sub->footer(
      "Examples:\n"
      "  romface convert take.trc -o take.c3d\n"
      "  romface convert session.c3d -o matt.trc --subject Matt --decimals 4");
  auto o = std::make_shared<ConvertOptions>();
  sub->add_option("take", o->in_path, "The take (TRC, C3D or .take)")->required()->type_name("IN");
  sub->add_option("-o,--output", o->out_path, "The converted take: OUT.trc, OUT.c3d or OUT.take")
      ->required()
      ->type_name("OUT");
  o->decimals_option =
      whole_number(sub->add_option("--decimals", o->decimals,
                                   "TRC output: decimals of the positions (default 6)"),
                   0, kMaxDecimals);
  add_take_read_flags(*sub, o->reading);
  return Command{sub, [o] { return run_convert(*o); }};
});

}  // namespace
}  // namespace romface::cli
