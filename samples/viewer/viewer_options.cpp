#include "viewer_options.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace romface_viewer {
namespace {

bool parse_float(const char* text, float& value) {
  char* end = nullptr;
  errno = 0;
  const float parsed = std::strtof(text, &end);
  if (end == text || *end != '\0' || errno != 0 || !std::isfinite(parsed)) return false;
  value = parsed;
  return true;
}

bool parse_int(const char* text, int minimum, int maximum, int& value) {
  char* end = nullptr;
  errno = 0;
  const long parsed = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno != 0 || parsed < minimum || parsed > maximum)
    return false;
  value = static_cast<int>(parsed);
  return true;
}

}  // namespace

const char* viewer_usage() {
  return "usage: romface_viewer MODEL.glb [--screenshot OUT.png] [--width W] [--height H]\n"
         "                      [--yaw DEG] [--pitch DEG] [--samples N] [--test-pose JOINT=DEG]...\n"
         "                      [--animation NAME|INDEX [--time SECONDS]]\n"
         "  --screenshot OUT.png  render one frame offscreen (hidden window), write it, exit\n"
         "  --width W, --height H image or window size in pixels (default 960 x 720)\n"
         "  --yaw DEG, --pitch DEG camera orbit; yaw 0, pitch 0 looks at the face from the front\n"
         "  --samples N           MSAA samples for --screenshot (default 4, 0 disables)\n"
         "  --test-pose JOINT=DEG rotate JOINT about its local X axis by DEG degrees\n"
         "                        (repeatable; jaw=15 opens the mouth; applied after --animation)\n"
         "  --animation NAME      pose from the model's animation NAME (or its index); the window\n"
         "                        loops it, --screenshot samples it at --time (default 0 s)\n"
         "Interactive: drag with the left mouse button to orbit, wheel to zoom, Esc to quit.\n";
}

bool parse_viewer_options(int argc, const char* const* argv, ViewerOptions& options,
                          std::string& error) {
  options = ViewerOptions();
  for (int index = 1; index < argc; ++index) {
    const std::string argument = argv[index];
    const bool has_value = index + 1 < argc;
    auto value_missing = [&]() {
      error = argument + " needs a value";
      return false;
    };
    if (argument == "--help" || argument == "-h") {
      options.show_help = true;
    } else if (argument == "--screenshot") {
      if (!has_value) return value_missing();
      options.screenshot_path = argv[++index];
    } else if (argument == "--width" || argument == "--height") {
      if (!has_value) return value_missing();
      int& target = argument == "--width" ? options.width : options.height;
      if (!parse_int(argv[++index], 16, 8192, target)) {
        error = argument + ": \"" + argv[index] + "\" is not a size from 16 to 8192";
        return false;
      }
    } else if (argument == "--samples") {
      if (!has_value) return value_missing();
      if (!parse_int(argv[++index], 0, 64, options.samples)) {
        error = argument + ": \"" + argv[index] + "\" is not a sample count from 0 to 64";
        return false;
      }
    } else if (argument == "--yaw" || argument == "--pitch") {
      if (!has_value) return value_missing();
      float& target = argument == "--yaw" ? options.yaw_degrees : options.pitch_degrees;
      if (!parse_float(argv[++index], target)) {
        error = argument + ": \"" + argv[index] + "\" is not a number of degrees";
        return false;
      }
    } else if (argument == "--animation") {
      if (!has_value) return value_missing();
      options.animation = argv[++index];
    } else if (argument == "--time") {
      if (!has_value) return value_missing();
      if (!parse_float(argv[++index], options.time_seconds)) {
        error = argument + ": \"" + argv[index] + "\" is not a number of seconds";
        return false;
      }
    } else if (argument == "--test-pose") {
      if (!has_value) return value_missing();
      const std::string spec = argv[++index];
      const size_t equals = spec.find('=');
      TestPoseRotation rotation;
      if (equals == std::string::npos || equals == 0 ||
          !parse_float(spec.c_str() + equals + 1, rotation.degrees)) {
        error = "--test-pose: \"" + spec + "\" is not JOINT=DEGREES (e.g. jaw=15)";
        return false;
      }
      rotation.joint = spec.substr(0, equals);
      options.test_pose.push_back(rotation);
    } else if (!argument.empty() && argument[0] == '-') {
      error = "unknown option " + argument;
      return false;
    } else if (options.model_path.empty()) {
      options.model_path = argument;
    } else {
      error = "more than one model given (\"" + options.model_path + "\" and \"" + argument +
              "\")";
      return false;
    }
  }
  if (options.model_path.empty() && !options.show_help) {
    error = "no model given";
    return false;
  }
  return true;
}

}  // namespace romface_viewer
