// The viewer's command line.
#ifndef ROMFACE_VIEWER_VIEWER_OPTIONS_H
#define ROMFACE_VIEWER_VIEWER_OPTIONS_H

#include <string>
#include <vector>

namespace romface_viewer {

// A joint rotated about its local X axis on top of its rest rotation (`--test-pose jaw=15`).
struct TestPoseRotation {
  std::string joint;
  float degrees = 0.0f;
};

struct ViewerOptions {
  std::string model_path;
  std::string screenshot_path;  // empty: interactive window
  int width = 960;
  int height = 720;
  float yaw_degrees = 0.0f;
  float pitch_degrees = 0.0f;
  int samples = 4;  // MSAA
  std::vector<TestPoseRotation> test_pose;
  std::string animation;     // name or index; empty: no animation
  float time_seconds = 0.0f; // animation time for --screenshot (interactive mode loops)
  bool show_help = false;
};

const char* viewer_usage();

// False with `error` naming the bad argument.
bool parse_viewer_options(int argc, const char* const* argv, ViewerOptions& options,
                          std::string& error);

}  // namespace romface_viewer

#endif
