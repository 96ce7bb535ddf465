// `romface mapping suggest --model MODEL.glb --profile P.json -o M.json`: a first mapping to tune,
// from where the profile's markers sit on the model's skin (pipeline/mapping_suggest.h says how),
// checked as `mapping check` checks before it is written.
#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_io.h"
#include "command.h"
#include "gltf_model.h"
#include "mapping_check.h"
#include "mapping_json.h"
#include "mapping_suggest.h"
#include "number_flags.h"
#include "output_set.h"
#include "registration_flags.h"
#include "romface/romface.h"
#include "runtime_skeleton.h"

namespace romface::cli {
namespace {

struct SuggestCommandOptions {
  std::string model;
  std::string profile;
  std::string output;
  std::string axes = "x,y,z";
  std::vector<double> nudge_mm;
  std::vector<std::string> exclude;
  double max_distance_mm = 20.0;
  RegistrationFlags registration;  // --landmark, --no-landmark-names, --no-fit
};

struct ProfileHandle {
  romface_profile* profile = nullptr;
  ~ProfileHandle() { romface_profile_destroy(profile); }
};

std::array<std::string, 3> split_axes(const std::string& text) {
  std::array<std::string, 3> axes;
  size_t at = 0, count = 0;
  for (size_t i = 0; i <= text.size(); ++i)
    if (i == text.size() || text[i] == ',') {
      if (count == 3) throw UsageError{"--axes \"" + text + "\": expected three names, X,Y,Z"};
      axes[count++] = text.substr(at, i - at);
      at = i + 1;
    }
  if (count != 3) throw UsageError{"--axes \"" + text + "\": expected three names, X,Y,Z"};
  return axes;
}

int run_suggest(const SuggestCommandOptions& options) {
  OutputSet outputs({options.model, options.profile});
  outputs.add(options.output);
  romface_gltf::GltfModel model;
  std::string model_error;
  if (!romface_gltf::load_gltf_model(options.model, model, model_error))
    throw DataError{model_error};
  const std::string profile_text = read_input_file(options.profile);
  ProfileHandle profile;
  romface_load_desc desc{};
  desc.source_name = options.profile.c_str();
  romface_error error{};
  if (romface_profile_load_memory(profile_text.data(), profile_text.size(), &desc, &profile.profile,
                                  &error) != ROMFACE_OK)
    throw DataError{error.message};

  pipeline::SuggestOptions suggest;
  suggest.axes = split_axes(options.axes);
  suggest.max_distance = options.max_distance_mm / 1000.0;
  suggest.exclude = options.exclude;
  apply_registration_flags(options.registration, suggest);
  if (!options.nudge_mm.empty()) {
    if (options.nudge_mm.size() != 3) throw UsageError{"--nudge: expected X,Y,Z in millimetres"};
    suggest.nudge =
        glm::dvec3(options.nudge_mm[0], options.nudge_mm[1], options.nudge_mm[2]) / 1000.0;
  }
  const pipeline::SuggestResult result =
      pipeline::suggest_mapping(model, profile.profile, profile_text, options.profile, suggest);
  const std::string json = pipeline::dump_mapping_json(result.mapping);

  // What `mapping check` would say: the suggestion must pass it.
  const romface_gltf::RuntimeSkeleton skeleton(model);
  CheckOptions check;
  check.skeleton = &skeleton.desc();
  check.profile = profile.profile;
  check.model = &model;
  check.profile_text = &profile_text;
  check.profile_path = options.profile;
  std::string failures;
  size_t warnings = 0;
  for (const Problem& p : check_mapping_text(json, options.output, check)) {
    if (p.severity == Severity::error) failures += "\n  " + p.path + ": " + p.message;
    warnings += p.severity == Severity::warning ? 1 : 0;
  }
  if (!failures.empty())
    throw DataError{options.output +
                    ": the suggested mapping fails mapping check (a bug: please "
                    "report it with the model and the profile):" +
                    failures};
  outputs.write(options.output, json);
  outputs.commit();

  for (const pipeline::SuggestedBone& bone : result.bones)
    std::printf("%-20s <- %-20s %5.1f mm%s\n", bone.bone.c_str(), bone.marker.c_str(),
                bone.distance * 1000.0, bone.rotation ? "  (rotation)" : "");
  for (const std::string& line : result.undriven_markers)
    std::printf("undriven: %s\n", line.c_str());
  std::string how;
  char text[160];
  if (result.landmark_count > 0) {
    std::snprintf(text, sizeof text, "by %zu landmarks%s (%.1f mm RMS at them)",
                  result.landmark_count,
                  result.landmarks_by_name ? " (marker names that are bone names)" : "",
                  result.landmark_rms * 1000.0);
    how = text;
    if (result.axes != suggest.axes)
      how += "; the capture's axes turned: capture_to_model.axes " + result.axes[0] + "," +
             result.axes[1] + "," + result.axes[2];
  } else if (options.registration.no_fit) {
    how = "by the nose tip only";
  } else {
    std::snprintf(text, sizeof text, "by a fit (%zu iterations)", result.fit_iterations);
    how = text;
  }
  std::printf(
      "wrote %s: %zu bones driven; markers registered onto the skin %s; %.1f mm RMS from the "
      "skin, turned %.1f degrees, scale %.6g model units per %s; mapping check: 0 errors, %zu "
      "warning%s\n",
      options.output.c_str(), result.bones.size(), how.c_str(), result.fit_rms * 1000.0,
      result.fit_rotation_deg, result.scale, romface_profile_units(profile.profile), warnings,
      warnings == 1 ? "" : "s");
  const AttachResult& attached = result.attachments;
  for (const std::string& warning : attached.warnings)
    std::fprintf(stderr, "romface mapping suggest: warning: %s\n", warning.c_str());
  std::printf(
      "attachments: %zu markers, %.1f mm RMS from the skin, farthest %s %.1f mm; %zu "
      "warning%s\n",
      attached.markers.size(), attached.fit_rms * 1000.0,
      attached.markers[attached.farthest].marker.c_str(),
      attached.markers[attached.farthest].distance * 1000.0, attached.warnings.size(),
      attached.warnings.size() == 1 ? "" : "s");
  if (result.landmark_count == 0 && result.fit_rotation_deg > 30.0)
    std::fprintf(stderr,
                 "romface mapping suggest: warning: the fit turned the markers %.1f degrees: the "
                 "capture's axes may not be --axes %s,%s,%s (x,z,-y for a z-up capture); give "
                 "--axes, or 3 --landmark pairs, which find the axes\n",
                 result.fit_rotation_deg, result.axes[0].c_str(), result.axes[1].c_str(),
                 result.axes[2].c_str());
  return kExitOk;
}

const Registration registration(430, "mapping", [](CLI::App& app) {
  CLI::App& group = mapping_group(app);
  CLI::App* sub = group.add_subcommand(
      "suggest", "Suggest a mapping from where the profile's markers sit on the model's face");
  sub->footer(
      "The profile's rest markers, in the model's axes (--axes) and units, are registered onto "
      "the model by landmarks when there are 3 or more: the --landmark pairs (each marker onto "
      "the skin its bone moves, or a node's rest position), else the markers named as bones "
      "(case folded); a fit with rotation, translation and scale (a turn past 45 degrees "
      "corrects the axes written in capture_to_model). Without landmarks they are placed on the "
      "front of the skin: the most forward marker on the nose tip, then an iterative closest "
      "point fit (rotation, translation, a uniform scale within 0.8x-1.25x). Then --nudge is "
      "added. The jaw turns about x, "
      "driven by the chin (the profile's first jaw marker) moving down. Every other marker but "
      "the stable and jaw markers proposes the nearest bone not yet driven (nearest pairs first, "
      "up to --max-distance), measured to the weighted centre of the skin the bone moves; its "
      "limits are the marker's range in the profile scaled to the model. Bones named root, "
      "spine, neck, head, eye, tongue or teeth are never proposed. The mapping passes `mapping "
      "check` and says in a _comment per bone why. It also holds the \"attachments\" `mapping "
      "attach` writes: where each marker sits on the skin, with its skin weights.");
  auto options = std::make_shared<SuggestCommandOptions>();
  sub->add_option("--model", options->model, "Skinned glTF model")->required();
  sub->add_option("--profile", options->profile, "Performance profile JSON")->required();
  sub->add_option("-o,--output", options->output, "Mapping JSON to write")->required();
  sub->add_option("--axes", options->axes,
                  "capture_to_model.axes: model x,y,z as signed capture axes (x,z,-y: z-up)")
      ->capture_default_str();
  real_number(sub->add_option("--max-distance", options->max_distance_mm,
                              "Farthest marker-to-bone pair proposed")
                  ->type_name("MM")
                  ->capture_default_str(),
              0.0, 1000.0, true);
  sub->add_option("--nudge", options->nudge_mm,
                  "Move the registered markers by X,Y,Z millimetres (model axes) after the fit")
      ->delimiter(',')
      ->expected(3)
      ->type_name("X,Y,Z");
  sub->add_option("--exclude", options->exclude, "Bones never proposed")->delimiter(',');
  add_registration_flags(*sub, options->registration);
  return Command{sub, [options] { return run_suggest(*options); }};
});

}  // namespace
}  // namespace romface::cli
