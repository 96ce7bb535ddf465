// The take-reading flags every command that reads a take shares (inspect, clean, profile, bake,
// report, stream, convert), and the one function they read takes with.
//
//   TakeReadFlags reading;
//   add_take_read_flags(*sub, reading);               // --subject, --rate-from, --keep-origin
//   ...parse...
//   tools::Take take = read_take(path, reading);     // TRC, C3D or .take, by content
//
// A take is read by tools::load_take whatever its extension: C3D by its header's 0x50 key, the
// runtime's .take by its magic, TRC by its first line. The flags apply to one format each; one
// given for a file of another format is ignored with a warning.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "errors.h"
#include "take_io.h"

namespace romface::cli {

// The offline stages (editor_tools/pipeline) by their names: cli/ is their callers.
using namespace romface::pipeline;

struct TakeReadFlags {
  std::string subject;               // --subject NAME (C3D)
  std::string rate_from = "header";  // --rate-from header|time (TRC)
  bool keep_origin = false;          // --keep-origin (C3D)
  CLI::Option* subject_option = nullptr;
  CLI::Option* rate_from_option = nullptr;
  CLI::Option* keep_origin_option = nullptr;
};

// --subject, --rate-from, --keep-origin, in a "Reading the take" group.
void add_take_read_flags(CLI::App& app, TakeReadFlags& flags);

// The reader options the flags describe.
tools::TakeReadOptions take_read_options(const TakeReadFlags& flags);

// The format of the file at `path` from its first bytes; nullopt when it cannot be read, is no
// take (tools::load_take then says why) or is no regular file (a pipe: reading its first bytes
// would take them from the reader).
std::optional<tools::TakeFormat> sniff_take_format(const std::string& path);

// What read_take prints after reading: a warning for each flag given that does not apply to
// take.format, then the take's own warnings.
void print_take_warnings(const std::string& path, const tools::Take& take,
                         const TakeReadFlags& flags);

// Reads `path` with tools::load_take (on the worker pool), prints its warnings to stderr
// ("warning: ..."), and warns about a flag that does not apply to its format. Throws DataError
// with the reader's message (file, line:column or byte offset, culprit), and
// "<path>: the take has no frames" when `need_frames` and it has none.
tools::Take read_take(const std::string& path, const TakeReadFlags& flags, bool need_frames = true);

}  // namespace romface::cli
