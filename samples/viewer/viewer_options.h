// The viewer's command line.
#pragma once

#include <string>
#include <vector>

namespace romface_viewer {

// Headless live renders (--listen with --screenshot): the stream plays this long after its first
// frame before the picture is taken, so the face shows the stream as it runs, not its first pose.
constexpr double kLiveScreenshotSettleSeconds = 0.5;

// A joint rotated about its local X axis on top of its rest rotation (`--test-pose jaw=15`).
struct TestPoseRotation {
  std::string joint;
  float degrees = 0.0f;
};

struct ViewerOptions {
  std::string model_path;
  std::string screenshot_path;  // --screenshot: render one image and exit
  int width = 960;
  int height = 720;
  float yaw_degrees = 0.0f;
  float pitch_degrees = 0.0f;
  int samples = 4;  // MSAA
  std::vector<TestPoseRotation> test_pose;
  std::string animation;      // name or index; empty: no animation
  float time_seconds = 0.0f;  // --time: animation or take time for --screenshot
  bool show_help = false;
  bool labels = true;  // headless images: method names (--compare) and the time; --no-labels

  // Hosting the runtime: all three of profile, mapping and a source (take or listen) together.
  std::string profile_path;
  std::string mapping_path;
  std::string take_path;  // .trc or .c3d (raw frames) or .take (baked)
  // --also-take PATH (repeatable; headless --frames only): after --take, these takes in turn, the
  // frames shared out among all of them (or, with --fps, each take at that rate), numbered on
  // and in one contact sheet; each frame's label names its take.
  std::vector<std::string> also_takes;
  std::string subject;                 // --subject NAME: one subject's points of a C3D
  std::string rate_from = "header";    // --rate-from header|time (TRC)
  bool keep_origin = false;            // --keep-origin: C3D (0, 0, 0) samples are data
  std::string listen_address;          // --listen HOST:PORT (live frames over romface's UDP stream)
  std::string natnet_address;          // --natnet HOST[:PORT] (live frames from OptiTrack Motive)
  std::string marker_set;              // --marker-set NAME (NatNet)
  std::string natnet_local;            // --local IP (NatNet)
  std::string natnet_multicast;        // --multicast GROUP (NatNet)
  float live_timeout_seconds = 10.0f;  // --live-timeout: headless live renders give up after it
  bool live_timeout_given = false;
  std::string method =
      "default";  // default (the mapping's), rom, rom_thesis, displacement, direct, solve
  std::string compare_method;  // empty: one face
  float speed = 1.0f;
  bool loop = false;
  bool markers = false;         // marker overlay (on the face)
  bool markers_beside = false;  // --markers-beside: the overlay left of the head instead
  bool refine = false;          // --refine: live ROM refinement (romface_refine_desc)
  int frame_count = 0;          // --frames N: render N images into out_dir and exit (live: one
                                // per newly arrived frame)
  std::string out_dir;
  float fps = 0.0f;                // --fps: spacing of --frames; 0 spreads them over the take
  std::string ui_screenshot_path;  // --ui-screenshot: the interactive window after 60 frames
  std::string tune_bone;           // --tune BONE: open the tuning section on this bone

  bool headless() const { return !screenshot_path.empty() || frame_count > 0; }
  // A live source is given (--listen or --natnet).
  bool live() const { return !listen_address.empty() || !natnet_address.empty(); }
  // The live source's option for messages ("--listen", "--natnet"), "" without one.
  const char* live_option() const {
    return !listen_address.empty() ? "--listen" : !natnet_address.empty() ? "--natnet" : "";
  }
  bool hosts_runtime() const { return !take_path.empty() || live(); }
};

const char* viewer_usage();

// False with `error` naming the bad argument.
bool parse_viewer_options(int argc, const char* const* argv, ViewerOptions& options,
                          std::string& error);

}  // namespace romface_viewer
