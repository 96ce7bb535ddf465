// Live marker frames over UDP (romface stream) or NatNet (Motive) as a FrameSource, on the editor
// tools' StreamReceiver (docs/stream.md). It has no timeline: the host polls it once per display
// frame and solves at its own clock; a stalled stream delivers all-NaN frames, so the solver's
// dropout policy (hold, then ease to rest) applies.
#pragma once

#include <memory>
#include <string>

#include <romface/romface.h>

#include "frame_source.h"

namespace romface_viewer {

// Listens on "HOST:PORT" for frames of `rig`'s markers. Null with `error` on failure.
std::unique_ptr<FrameSource> open_live_source(const std::string& address, const romface_rig* rig,
                                              double profile_metres_per_unit, std::string& error);

// An OptiTrack NatNet server (natnet_source.cpp, docs/natnet.md): connects, keeps retrying, and
// says in live_status().message what is wrong (no server answered within 2 s, marker set not
// found ...). Null with `error` only for a bad address or socket.
struct NatNetSourceOptions {
  std::string address;          // HOST[:PORT]
  std::string marker_set;       // "" = the only one besides "all"
  std::string local;            // local interface IPv4, "" = automatic
  std::string multicast_group;  // "" = unicast
};
std::unique_ptr<FrameSource> open_natnet_source(const NatNetSourceOptions& options,
                                                const romface_rig* rig,
                                                double profile_metres_per_unit, std::string& error);

}  // namespace romface_viewer
