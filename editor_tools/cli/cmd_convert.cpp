// `romface convert IN -o OUT [--decimals N] [reading flags]`: a take from one format to another
// (TRC, C3D, the runtime's .take): the input told apart by content, the output by its extension,
// written atomically. Warnings say what the output format cannot keep (C3D: the Time column and
// gaps in the frame numbers; (0, 0, 0) samples that a C3D reader takes for missing).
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

// What a C3D cannot keep of `take`, as warnings.
void warn_c3d_losses(const std::string& in, const tools::Take& take) {
  const std::size_t frames = take.frame_count();
  const long first = take.frame_numbers[0] >= 1 ? take.frame_numbers[0] : 1;
  if (take.frame_numbers[0] < 1)
    std::fprintf(
        stderr,
        "warning: %s: frame numbers start at %ld; C3D frames start at 1 (written as %ld..%ld)\n",
        in.c_str(), take.frame_numbers[0], first, first + static_cast<long>(frames) - 1);
  for (std::size_t f = 1; f < frames; ++f)
    if (take.frame_numbers[f] != take.frame_numbers[0] + static_cast<long>(f)) {
      std::fprintf(
          stderr,
          "warning: %s: frame numbers are not consecutive (row %zu is frame %ld after %ld); C3D "
          "numbers the frames on from the first\n",
          in.c_str(), f + 1, take.frame_numbers[f], take.frame_numbers[f - 1]);
      break;
    }
  // C3D keeps no times: a reader gives (frame number - 1) / rate. More than 1% of a frame off
  // (not the rounding of a Time column written with few decimals) is worth a word.
  const double period = 1.0 / take.data_rate_hz;
  for (std::size_t f = 0; f < frames && f < take.times.size(); ++f) {
    const double expected = static_cast<double>(first + static_cast<long>(f) - 1) * period;
    if (!(std::abs(take.times[f] - expected) <= 0.01 * period)) {
      std::fprintf(
          stderr,
          "warning: %s: the Time column is not (frame number - 1) / rate (row %zu: %g s, not "
          "%g s); C3D keeps no times, a reader gives (frame number - 1) / rate\n",
          in.c_str(), f + 1, take.times[f], expected);
      break;
    }
  }
  std::size_t origin = 0;
  for (std::size_t i = 0; i + 2 < take.positions.size(); i += 3)
    origin +=
        take.positions[i] == 0.0 && take.positions[i + 1] == 0.0 && take.positions[i + 2] == 0.0;
  if (origin > 0)
    std::fprintf(
        stderr,
        "warning: %s: %zu samples are exactly (0, 0, 0); C3D readers take them for missing "
        "(romface: unless --keep-origin)\n",
        in.c_str(), origin);
  for (const std::string& name : take.marker_names)
    if (name.find(':') != std::string::npos) {
      std::fprintf(
          stderr,
          "warning: %s: marker \"%s\" has a ':'; C3D readers take the text before it for a "
          "subject prefix\n",
          in.c_str(), name.c_str());
      break;
    }
}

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
  if (format == tools::TakeFormat::c3d && take.data_rate_hz > 0.0) warn_c3d_losses(o.in_path, take);
  write_take_output(outputs, o.out_path, take, format, o.decimals, false);
  outputs.commit();
  timing_lap("write");
  std::printf("wrote %s: %s, %zu frames, %zu markers, %g Hz, %s (from %s, %s)\n",
              o.out_path.c_str(), tools::format_name(format), take.frame_count(),
              take.marker_count(), take.data_rate_hz, tools::unit_name(take.units),
              o.in_path.c_str(), tools::format_name(take.format));
  return kExitOk;
}

const Registration registration(15, [](CLI::App& app) {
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
