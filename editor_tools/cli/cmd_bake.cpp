// `romface bake`: run the runtime over every frame of a take and write the model with one glTF
// animation (a LINEAR channel per driven bone property, at the take's rate). The take is cleaned
// exactly as the profile was built, then solved with ROMFACE_FRAME_CLEANED.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bake.h"
#include "cli_io.h"
#include "command.h"
#include "method_names.h"
#include "output_set.h"
#include "romface/romface.h"
#include "take_flags.h"
#include "take_output.h"
#include "take_io.h"

namespace romface::cli {
namespace {

struct BakeOptions {
  std::string take_path;
  std::string out_path;
  std::string take_out_path;
  BakeSettings settings;  // --profile, --mapping, --model, --method
  TakeReadFlags reading;
};

std::string file_stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name;
}

// Method solve: how far the attached markers' skin points ended from their targets (model units,
// shown in mm for a metre model), RMS over frames, median and worst frame.
void print_fit_residual(std::vector<float> fit_rms, size_t evaluations) {
  if (fit_rms.empty()) return;
  double sum = 0.0;
  for (const float r : fit_rms) sum += double(r) * double(r);
  const double rms = std::sqrt(sum / double(fit_rms.size()));
  std::sort(fit_rms.begin(), fit_rms.end());
  std::printf(
      "  skin fit residual (model units x 1000): RMS %.3f, median frame %.3f, worst %.3f; %.1f "
      "cost evaluations per frame\n",
      1000.0 * rms, 1000.0 * double(fit_rms[fit_rms.size() / 2]), 1000.0 * double(fit_rms.back()),
      double(evaluations) / double(fit_rms.size()));
}

// The summary on stdout: frames, cleaning, each bone's channels and clamped frames, timing.
void print_bake_summary(const BakeOptions& options, const BakeRig& rig, const tools::Take& take,
                        const tools::CleanReport& clean_report, const BakeResult& result) {
  const std::vector<DrivenBone>& bones = rig.bones;
  const size_t frames = take.frame_count();
  const double duration = result.times.empty() ? 0.0 : result.times.back();
  std::printf("baked %s: %zu frames at %g Hz (%.2f s), %zu bones driven, method %s\n",
              result.animation.name.c_str(), frames, take.data_rate_hz, duration, bones.size(),
              options.settings.method.c_str());
  if (clean_report.gaps_left || clean_report.frames_unstabilised)
    std::printf("  cleaning: %zu gaps left unfilled, %zu frames unstabilised\n",
                clean_report.gaps_left, clean_report.frames_unstabilised);
  size_t name_width = 4;
  for (const DrivenBone& bone : bones) name_width = std::max(name_width, bone.name.size());
  std::printf("  %-*s  %-20s  %s\n", static_cast<int>(name_width), "bone", "channels",
              "frames clamped");
  for (size_t b = 0; b < bones.size(); ++b) {
    const char* channels = bones[b].translation && bones[b].rotation ? "translation+rotation"
                           : bones[b].rotation                       ? "rotation"
                                                                     : "translation";
    std::printf(
        "  %-*s  %-20s  %zu (%.1f%%)\n", static_cast<int>(name_width), bones[b].name.c_str(),
        channels, result.clamped_frames[b],
        100.0 * static_cast<double>(result.clamped_frames[b]) / static_cast<double>(frames));
  }
  std::printf("  frames with any bone clamped: %zu of %zu\n", result.frames_any_clamped, frames);
  if (result.outlier_samples)
    std::printf(
        "  outliers (a ghost: beyond the profile's ranges, held as missing): %zu "
        "marker-frames in %zu frames\n",
        result.outlier_samples, result.outlier_frames);
  if (result.swapped_samples)
    std::printf("  label swaps read back: %zu marker-frames\n", result.swapped_samples);
  print_fit_residual(result.fit_rms, result.fit_evaluations);
  std::printf("solve: %zu frames in %.2f ms (%.2f us per frame)\n", frames,
              result.solve_seconds * 1e3, result.solve_seconds * 1e6 / static_cast<double>(frames));
  std::printf("wrote %s (animation \"%s\", %zu channels)\n", options.out_path.c_str(),
              result.animation.name.c_str(), result.animation.channels.size());
  if (!options.take_out_path.empty())
    std::printf("wrote %s (cleaned take, %zu frames x %zu markers)\n",
                options.take_out_path.c_str(), frames, take.marker_count());
}

int run_bake(const BakeOptions& options) {
  const BakeSettings& settings = options.settings;
  const std::vector<std::string> inputs = {options.take_path, settings.profile_path,
                                           settings.mapping_path, settings.model_path};
  refuse_to_overwrite_inputs(options.out_path, inputs);
  if (!options.take_out_path.empty()) {
    refuse_to_overwrite_inputs(options.take_out_path, inputs);
    if (options.take_out_path == options.out_path)
      throw UsageError{"-o and --take-out name the same file " + options.out_path};
  }
  OutputSet outputs(inputs);  // both outputs checked now, renamed together at the end
  outputs.add(options.out_path);
  if (!options.take_out_path.empty()) outputs.add(options.take_out_path);
  BakeRig rig = load_bake_rig(settings);

  tools::Take take = read_take(options.take_path, options.reading);
  if (!(take.data_rate_hz > 0.0) || !std::isfinite(take.data_rate_hz))
    throw DataError{options.take_path + ": DataRate " + std::to_string(take.data_rate_hz) +
                    " is not a positive rate"};
  const tools::CleanReport clean_report =
      clean_take_like_profile(take, options.take_path, rig.profile);

  const RigMarkerRemap remap = remap_rig_markers(rig, take, options.take_path);
  if (remap.lacking_count)
    std::fprintf(stderr,
                 "romface bake: warning: %s lacks %zu profile marker(s), solved as missing: %s\n",
                 options.take_path.c_str(), remap.lacking_count, remap.lacking.c_str());

  const BakeResult result =
      solve_take(rig, take, remap, options.take_path, file_stem(options.take_path));
  if (result.animation.channels.empty()) {
    std::fprintf(stderr,
                 "romface bake: warning: %s drives no bone: %s is written without an animation\n",
                 settings.mapping_path.c_str(), options.out_path.c_str());
  } else {
    std::string message;
    if (!romface_gltf::add_baked_animation(rig.gltf, result.animation, message))
      throw DataError{options.out_path + ": " + message};
  }
  outputs.write(options.out_path, romface_gltf::glb_bytes(rig.gltf));
  if (!options.take_out_path.empty())
    write_baked_take(outputs, options.take_out_path, take, true, false);
  outputs.commit();
  print_bake_summary(options, rig, take, clean_report, result);
  return kExitOk;
}

const Registration registration(60, "bake", [](CLI::App& app) {
  auto options = std::make_shared<BakeOptions>();
  CLI::App* sub = app.add_subcommand(
      "bake",
      "Solve every frame of a take with the runtime and write the model with one glTF animation "
      "(a LINEAR channel per driven bone property at the take's rate). The take is cleaned exactly "
      "as the profile was built (its \"cleaning\" block, its stabilisation references) and solved "
      "as ROMFACE_FRAME_CLEANED.");
  sub->add_option("take", options->take_path, "Take to bake (TRC, C3D or .take)")->required();
  sub->add_option("--profile", options->settings.profile_path, "Performance profile (.json)")
      ->required();
  sub->add_option("--mapping", options->settings.mapping_path, "Mapping (.json)")->required();
  sub->add_option("--model", options->settings.model_path,
                  "Skinned glTF model (.glb/.gltf); its skin is the skeleton")
      ->required();
  sub->add_option("-o,--output", options->out_path, "Output model with the animation (.glb)")
      ->required();
  sub->add_option("--method", options->settings.method,
                  "Solve method for every bone (default: each bone's method in the mapping)")
      ->check(CLI::IsMember(method_names(true)));
  sub->add_option("--take-out", options->take_out_path,
                  "Also write the cleaned take in the runtime's baked-take format (.take)");
  add_take_read_flags(*sub, options->reading);
  return Command{sub, [options] { return run_bake(*options); }};
});

}  // namespace
}  // namespace romface::cli
