// A take on disk as a FrameSource: a TRC or C3D (read with romface_tools_core's load_take, told
// apart by content; frames RAW: the solver stabilises them with the profile's settings) or a
// baked .take (romface_take_load_file, frames CLEANED when the take says so). Markers are matched
// to the rig's by name; the rig markers the take lacks are NaN (missing) in every frame.
#pragma once

#include <memory>
#include <string>

#include <romface/romface.h>

#include "frame_source.h"
#include "take_io.h"

namespace romface_viewer {

// Opens `path` (".take": baked take; anything else: TRC or C3D by its content, read with
// `read_options`: --subject, --rate-from, --keep-origin) for `rig`, whose profile's units are
// `profile_metres_per_unit` (positions are converted when the take's units differ). On failure
// returns null with `error` naming the file. `warning` receives a note about rig markers the
// take lacks (empty when it has them all).
std::unique_ptr<FrameSource> open_take_source(
    const std::string& path, const romface_rig* rig, double profile_metres_per_unit,
    std::string& warning, std::string& error,
    const romface::tools::TakeReadOptions& read_options = {});

}  // namespace romface_viewer
