#include "viewer_options.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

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

bool is_method_name(const std::string& name, bool allow_default) {
  return (allow_default && name == "default") || name == "rom" || name == "rom_thesis" ||
         name == "displacement" || name == "direct" || name == "solve";
}

bool check_combinations(const ViewerOptions& options, std::string& error) {
  const bool runtime_option = !options.profile_path.empty() || !options.mapping_path.empty();
  const std::string live = options.live_option();
  if (runtime_option || options.hosts_runtime()) {
    if (options.profile_path.empty() || options.mapping_path.empty() || !options.hosts_runtime()) {
      error = "--profile, --mapping and --take (or --listen or --natnet) go together";
      return false;
    }
    if (!options.listen_address.empty() && !options.natnet_address.empty()) {
      error = "--listen and --natnet exclude each other";
      return false;
    }
    if (!options.take_path.empty() && options.live()) {
      error = "--take and " + live + " exclude each other";
      return false;
    }
    if (!options.animation.empty()) {
      error = "--animation is for models without a take";
      return false;
    }
  }
  if ((!options.marker_set.empty() || !options.natnet_local.empty() ||
       !options.natnet_multicast.empty()) &&
      options.natnet_address.empty()) {
    error = !options.marker_set.empty()     ? "--marker-set needs --natnet"
            : !options.natnet_local.empty() ? "--local needs --natnet"
                                            : "--multicast needs --natnet";
    return false;
  }
  if (options.refine && !options.hosts_runtime()) {
    error = "--refine needs --profile, --mapping and a take or a live source";
    return false;
  }
  if (options.frame_count > 0 && options.out_dir.empty()) {
    error = "--frames needs --out-dir";
    return false;
  }
  if (options.frame_count == 0 && (!options.out_dir.empty() || options.fps > 0.0f)) {
    error = "--out-dir and --fps need --frames";
    return false;
  }
  if (options.frame_count > 0 && !options.screenshot_path.empty()) {
    error = "--screenshot and --frames exclude each other";
    return false;
  }
  if (!options.ui_screenshot_path.empty() && options.headless()) {
    error = "--ui-screenshot is for the window, not with --screenshot or --frames";
    return false;
  }
  if (options.frame_count > 0 && !options.hosts_runtime()) {
    error = "--frames needs a take (--take) or a live source (--listen or --natnet)";
    return false;
  }
  if (!options.also_takes.empty() && (options.take_path.empty() || options.frame_count == 0)) {
    error = "--also-take is for headless --frames of a --take";
    return false;
  }
  if (!options.also_takes.empty() && options.fps <= 0.0f &&
      options.frame_count < int(options.also_takes.size() + 1)) {
    error = "--frames " + std::to_string(options.frame_count) + " is fewer than the " +
            std::to_string(options.also_takes.size() + 1) + " takes (--take and --also-take)";
    return false;
  }
  if (options.live() && options.fps > 0.0f) {
    error = "--fps is for takes: with " + live + ", --frames renders one image per arriving frame";
    return false;
  }
  if (options.live_timeout_given &&
      !(options.live() && (options.headless() || !options.ui_screenshot_path.empty()))) {
    error =
        "--live-timeout is for live renders (--listen or --natnet with --frames, --screenshot or "
        "--ui-screenshot)";
    return false;
  }
  return true;
}

// The command line being read: argv[index] is the option at hand.
struct Args {
  int argc;
  const char* const* argv;
  int index;
  std::string argument;

  bool has_value() const { return index + 1 < argc; }
};

// What an option group made of the argument: not one of its options, read, or an error.
enum class Parsed { not_mine, ok, failed };

Parsed value_missing(const Args& a, std::string& error) {
  error = a.argument + " needs a value";
  return Parsed::failed;
}

Parsed fail(std::string message, std::string& error) {
  error = std::move(message);
  return Parsed::failed;
}

// What is rendered and how: outputs, image size, camera, time, frames, speed.
Parsed parse_render_option(Args& a, ViewerOptions& options, std::string& error) {
  const std::string& argument = a.argument;
  const char* const* argv = a.argv;
  int& index = a.index;
  if (argument == "--screenshot" || argument == "--ui-screenshot") {
    if (!a.has_value()) return value_missing(a, error);
    (argument == "--screenshot" ? options.screenshot_path : options.ui_screenshot_path) =
        argv[++index];
  } else if (argument == "--width" || argument == "--height") {
    if (!a.has_value()) return value_missing(a, error);
    int& target = argument == "--width" ? options.width : options.height;
    if (!parse_int(argv[++index], 16, 8192, target))
      return fail(argument + ": \"" + argv[index] + "\" is not a size from 16 to 8192", error);
  } else if (argument == "--samples") {
    if (!a.has_value()) return value_missing(a, error);
    if (!parse_int(argv[++index], 0, 64, options.samples))
      return fail(argument + ": \"" + argv[index] + "\" is not a sample count from 0 to 64", error);
  } else if (argument == "--yaw" || argument == "--pitch") {
    if (!a.has_value()) return value_missing(a, error);
    float& target = argument == "--yaw" ? options.yaw_degrees : options.pitch_degrees;
    if (!parse_float(argv[++index], target))
      return fail(argument + ": \"" + argv[index] + "\" is not a number of degrees", error);
  } else if (argument == "--time") {
    if (!a.has_value()) return value_missing(a, error);
    if (!parse_float(argv[++index], options.time_seconds))
      return fail(argument + ": \"" + argv[index] + "\" is not a number of seconds", error);
  } else if (argument == "--speed" || argument == "--fps") {
    if (!a.has_value()) return value_missing(a, error);
    float& target = argument == "--speed" ? options.speed : options.fps;
    if (!parse_float(argv[++index], target) || target <= 0.0f || target > 1000.0f)
      return fail(argument + ": \"" + argv[index] + "\" is not a positive number", error);
  } else if (argument == "--frames") {
    if (!a.has_value()) return value_missing(a, error);
    if (!parse_int(argv[++index], 1, 100000, options.frame_count))
      return fail(argument + ": \"" + argv[index] + "\" is not a frame count from 1 to 100000",
                  error);
  } else {
    return Parsed::not_mine;
  }
  return Parsed::ok;
}

// A JOINT=DEGREES test pose rotation.
Parsed parse_test_pose(const std::string& spec, ViewerOptions& options, std::string& error) {
  const size_t equals = spec.find('=');
  TestPoseRotation rotation;
  if (equals == std::string::npos || equals == 0 ||
      !parse_float(spec.c_str() + equals + 1, rotation.degrees))
    return fail("--test-pose: \"" + spec + "\" is not JOINT=DEGREES (e.g. jaw=15)", error);
  rotation.joint = spec.substr(0, equals);
  options.test_pose.push_back(rotation);
  return Parsed::ok;
}

// What is shown: the files, the live source, the methods, how a take is read, the test pose.
Parsed parse_input_option(Args& a, ViewerOptions& options, std::string& error) {
  const std::string& argument = a.argument;
  const char* const* argv = a.argv;
  int& index = a.index;
  if (argument == "--also-take") {
    if (!a.has_value()) return value_missing(a, error);
    options.also_takes.push_back(argv[++index]);
    return Parsed::ok;
  }
  if (argument == "--profile" || argument == "--mapping" || argument == "--take" ||
      argument == "--listen" || argument == "--out-dir" || argument == "--natnet" ||
      argument == "--marker-set" || argument == "--local" || argument == "--multicast") {
    if (!a.has_value()) return value_missing(a, error);
    std::string& target = argument == "--profile"      ? options.profile_path
                          : argument == "--mapping"    ? options.mapping_path
                          : argument == "--take"       ? options.take_path
                          : argument == "--listen"     ? options.listen_address
                          : argument == "--natnet"     ? options.natnet_address
                          : argument == "--marker-set" ? options.marker_set
                          : argument == "--local"      ? options.natnet_local
                          : argument == "--multicast"  ? options.natnet_multicast
                                                       : options.out_dir;
    target = argv[++index];
  } else if (argument == "--animation") {
    if (!a.has_value()) return value_missing(a, error);
    options.animation = argv[++index];
  } else if (argument == "--method" || argument == "--compare") {
    if (!a.has_value()) return value_missing(a, error);
    const std::string name = argv[++index];
    if (!is_method_name(name, argument == "--method"))
      return fail(argument + ": \"" + name + "\" is not a method (" +
                      (argument == "--method" ? "default, " : "") +
                      "rom, rom_thesis, displacement, direct, solve)",
                  error);
    (argument == "--method" ? options.method : options.compare_method) = name;
  } else if (argument == "--tune") {
    if (!a.has_value()) return value_missing(a, error);
    options.tune_bone = argv[++index];
  } else if (argument == "--live-timeout") {
    if (!a.has_value()) return value_missing(a, error);
    if (!parse_float(argv[++index], options.live_timeout_seconds) ||
        options.live_timeout_seconds <= 0.0f || options.live_timeout_seconds > 3600.0f)
      return fail(argument + ": \"" + argv[index] + "\" is not a number of seconds in (0, 3600]",
                  error);
    options.live_timeout_given = true;
  } else if (argument == "--subject") {
    if (!a.has_value()) return value_missing(a, error);
    options.subject = argv[++index];
  } else if (argument == "--rate-from") {
    if (!a.has_value()) return value_missing(a, error);
    options.rate_from = argv[++index];
    if (options.rate_from != "header" && options.rate_from != "time")
      return fail(argument + ": \"" + options.rate_from + "\" is not header or time", error);
  } else if (argument == "--test-pose") {
    if (!a.has_value()) return value_missing(a, error);
    return parse_test_pose(argv[++index], options, error);
  } else {
    return Parsed::not_mine;
  }
  return Parsed::ok;
}

// Options without a value.
bool parse_flag(const std::string& argument, ViewerOptions& options) {
  if (argument == "--help" || argument == "-h") options.show_help = true;
  else if (argument == "--keep-origin") options.keep_origin = true;
  else if (argument == "--loop") options.loop = true;
  else if (argument == "--no-labels") options.labels = false;
  else if (argument == "--markers") options.markers = true;
  else if (argument == "--markers-beside") options.markers = options.markers_beside = true;
  else if (argument == "--refine") options.refine = true;
  else return false;
  return true;
}

}  // namespace

const char* viewer_usage() {
  return "usage: romface_viewer MODEL.glb [--profile P.json --mapping M.json --take "
         "T.trc|T.c3d|T.take]\n"
         "                      [--method M] [--compare M] [--speed X] [--loop] [--markers]\n"
         "                      [--screenshot OUT.png [--time T]] [--frames N --out-dir DIR [--fps "
         "F]]\n"
         "                      [--listen HOST:PORT | --natnet HOST[:PORT] [--marker-set NAME]\n"
         "                       [--local IP] [--multicast GROUP]] [--live-timeout S] [--refine]\n"
         "                      [--width W] [--height H]\n"
         "                      [--yaw DEG] [--pitch DEG] [--samples N] [--test-pose "
         "JOINT=DEG]...\n"
         "                      [--animation NAME|INDEX] [--ui-screenshot OUT.png]\n"
         "  --profile P.json      performance profile (romface profile)\n"
         "  --mapping M.json      mapping from the profile's markers to the model's bones\n"
         "  --take T.trc|T.c3d|T.take  marker take to play: a TRC or C3D (raw frames, stabilised\n"
         "                        by the solver) or a baked .take (romface bake)\n"
         "  --also-take T         (repeatable) headless --frames: these takes after --take, the\n"
         "                        frames shared out among them (with --fps: each take at that\n"
         "                        rate), numbered on, in one contact sheet, labelled with the "
         "take\n"
         "  --subject NAME        C3D: play this subject's points (a file with several subjects)\n"
         "  --rate-from header|time  TRC: the rate from DataRate (default) or the Time column\n"
         "  --keep-origin         C3D: samples at exactly (0, 0, 0) are data, not missing\n"
         "  --listen HOST:PORT    live marker frames over UDP (romface stream, docs/stream.md) "
         "instead\n"
         "                        of a take; port 0 listens on any free port (printed). Headless,\n"
         "                        --frames N renders one image per newly arrived frame and prints\n"
         "                        its stream frame number; --screenshot waits for the first "
         "frame,\n"
         "                        plays 0.5 s of stream, then renders the latest\n"
         "  --natnet HOST[:PORT]  live marker frames from an OptiTrack NatNet server (Motive, or\n"
         "                        romface stream --natnet-server; docs/natnet.md): command port "
         "1510\n"
         "                        by default; the panel shows the server, rate, frames, drops and\n"
         "                        occluded markers; headless modes as for --listen\n"
         "  --marker-set NAME     NatNet: the face's marker set (default: the only one besides "
         "all)\n"
         "  --local IP            NatNet: the local interface to use\n"
         "  --multicast GROUP     NatNet: receive the frames multicast (Motive's 239.255.42.99)\n"
         "  --live-timeout S      live renders: fail when no frame arrives for S seconds (default "
         "10)\n"
         "  --refine              live ROM refinement: widen the profile's ranges when the actor "
         "goes\n"
         "                        past them (romface_refine_desc)\n"
         "  --method M            default (the mapping's), rom, rom_thesis, displacement or "
         "direct\n"
         "  --compare M           a second face solved with method M, to the right of the first\n"
         "  --speed X             playback speed (default 1)\n"
         "  --loop                loop the take\n"
         "  --markers             show the stabilised markers on the face, coloured by region,\n"
         "                        each with a line to the bone it drives (placed by the\n"
         "                        mapping's capture_to_model and a fit onto the skin)\n"
         "  --markers-beside      show them left of the face instead, with grey rest dots\n"
         "  --screenshot OUT.png  render one frame offscreen (hidden window), write it, exit\n"
         "  --time T              take (or animation) time in seconds of --screenshot, or where "
         "the\n"
         "                        window starts playing (default 0); every take frame up to T is\n"
         "                        solved first, as in playback\n"
         "  --frames N            render N frames spread over the take (or --fps apart; live: one "
         "per\n"
         "                        arriving frame) to\n"
         "  --out-dir DIR         DIR/frame_0000.png ..., print their paths, exit\n"
         "  --fps F               spacing of --frames (default: N frames over the whole take)\n"
         "  --tune BONE           open the panel's tuning section on BONE (a mapped bone):\n"
         "                        edit its method, limits, gain and saturation with the face\n"
         "                        answering at once; undo/redo (Ctrl+Z, Ctrl+Shift+Z), save\n"
         "                        (Ctrl+S, atomic, the file's layout kept). The mapping and\n"
         "                        profile files are reloaded when they change on disk\n"
         "  --no-labels           headless images without the method names (--compare) and\n"
         "                        the take time written on them\n"
         "  --ui-screenshot OUT.png  open the window with its panel, play 60 frames at 60 Hz, "
         "write\n"
         "                        what the window shows, exit (for documentation); with --listen "
         "the\n"
         "                        60 frames count from the first live frame\n"
         "  --width W, --height H image or window size in pixels (default 960 x 720)\n"
         "  --yaw DEG, --pitch DEG camera orbit; yaw 0, pitch 0 looks at the face from the front\n"
         "  --samples N           MSAA samples for offscreen renders (default 4, 0 disables)\n"
         "  --test-pose JOINT=DEG rotate JOINT about its local X axis by DEG degrees\n"
         "                        (repeatable; jaw=15 opens the mouth; applied last)\n"
         "  --animation NAME      pose from the model's animation NAME (or its index) when no "
         "take\n"
         "                        is given; the window loops it, --screenshot samples it at "
         "--time\n"
         "Interactive: drag with the left mouse button to orbit, wheel to zoom. Keys: Space "
         "play/pause,\n"
         "Left/Right frame step, Home rest (first frame), M cycle method, C compare, O marker "
         "overlay,\n"
         "L loop, +/- speed, Esc quit.\n";
}

bool parse_viewer_options(int argc, const char* const* argv, ViewerOptions& options,
                          std::string& error) {
  options = ViewerOptions();
  for (int index = 1; index < argc; ++index) {
    Args a{argc, argv, index, argv[index]};
    const std::string& argument = a.argument;
    if (parse_flag(argument, options)) continue;
    Parsed parsed = parse_render_option(a, options, error);
    if (parsed == Parsed::not_mine) parsed = parse_input_option(a, options, error);
    index = a.index;
    if (parsed == Parsed::failed) return false;
    if (parsed == Parsed::ok) continue;
    if (!argument.empty() && argument[0] == '-') {
      error = "unknown option " + argument;
      return false;
    }
    if (!options.model_path.empty()) {
      error = "more than one model given (\"" + options.model_path + "\" and \"" + argument + "\")";
      return false;
    }
    options.model_path = argument;
  }
  if (options.show_help) return true;
  if (options.model_path.empty()) {
    error = "no model given";
    return false;
  }
  return check_combinations(options, error);
}

}  // namespace romface_viewer
