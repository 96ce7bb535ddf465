// `romface mapping attach MAPPING.json --model MODEL.glb --profile P.json -o OUT.json`: where each
// of the profile's markers sits on the model's skin (pipeline/mapping_attach.h says how), written
// as the mapping's "attachments", everything else in the mapping kept.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_io.h"
#include "command.h"
#include "gltf_model.h"
#include "json_input.h"
#include "mapping_attach.h"
#include "mapping_json.h"
#include "mapping_suggest.h"
#include "output_set.h"
#include "registration_flags.h"
#include "romface/romface.h"
#include "runtime_skeleton.h"

namespace romface::cli {
namespace {

struct AttachCommandOptions {
  std::string mapping;
  std::string model;
  std::string profile;
  std::string output;
  RegistrationFlags registration;  // --landmark, --no-landmark-names, --no-fit
};

struct Handles {
  romface_profile* profile = nullptr;
  romface_mapping* mapping = nullptr;
  romface_rig* rig = nullptr;
  ~Handles() {
    romface_rig_destroy(rig);
    romface_mapping_destroy(mapping);
    romface_profile_destroy(profile);
  }
};

// The registration's options from the flags and the mapping's capture_to_model.
SuggestOptions registration_options(const AttachCommandOptions& options, const OrderedJson& doc) {
  SuggestOptions registration;
  apply_registration_flags(options.registration, registration);
  // The runtime loaded the mapping: capture_to_model's axes and scale are valid when present.
  const auto capture = doc.find("capture_to_model");
  if (capture == doc.end()) return registration;
  if (capture->contains("axes"))
    for (size_t a = 0; a < 3; ++a) registration.axes[a] = (*capture)["axes"][a].get<std::string>();
  if (capture->contains("scale")) registration.scale = (*capture)["scale"].get<double>();
  return registration;
}

// The written mapping loads and binds to the model's skeleton and the profile (else a bug).
void require_rig(const std::string& json, const std::string& output, Handles& handles,
                 const romface_gltf::GltfModel& model) {
  romface_load_desc desc{};
  desc.source_name = output.c_str();
  romface_error error{};
  romface_mapping* written = nullptr;
  if (romface_mapping_load_memory(json.data(), json.size(), &desc, &written, &error) != ROMFACE_OK)
    throw DataError{"the attached mapping does not load (a bug: please report it): " +
                    std::string(error.message)};
  romface_mapping_destroy(handles.mapping);
  handles.mapping = written;
  const romface_gltf::RuntimeSkeleton skeleton(model);
  if (romface_rig_create(handles.profile, handles.mapping, &skeleton.desc(), nullptr, &handles.rig,
                         &error) != ROMFACE_OK)
    throw DataError{std::string(error.message)};
}

void print_summary(const AttachCommandOptions& options, const AttachResult& result) {
  for (const AttachedMarker& a : result.markers) {
    std::string weights;
    for (const auto& [bone, w] : a.weights) {
      char text[64];
      std::snprintf(text, sizeof text, "%s%s %.2f", weights.empty() ? "" : ", ", bone.c_str(), w);
      weights += text;
    }
    std::printf("%-20s %5.1f mm  %s\n", a.marker.c_str(), a.distance * 1000.0, weights.c_str());
  }
  for (const std::string& warning : result.warnings)
    std::fprintf(stderr, "romface mapping attach: warning: %s\n", warning.c_str());
  const AttachedMarker& far = result.markers[result.farthest];
  std::printf(
      "wrote %s: %zu markers attached %s; %.1f mm RMS from the skin, farthest %s %.1f mm; %zu "
      "warning%s\n",
      options.output.c_str(), result.markers.size(), result.how.c_str(), result.fit_rms * 1000.0,
      far.marker.c_str(), far.distance * 1000.0, result.warnings.size(),
      result.warnings.size() == 1 ? "" : "s");
}

int run_attach(const AttachCommandOptions& options) {
  OutputSet outputs({options.mapping, options.model, options.profile});
  outputs.add(options.output);
  const std::string text = read_input_file(options.mapping);
  Handles handles;
  romface_load_desc desc{};
  desc.source_name = options.mapping.c_str();
  romface_error error{};
  if (romface_mapping_load_memory(text.data(), text.size(), &desc, &handles.mapping, &error) !=
      ROMFACE_OK)
    throw DataError{error.message};
  OrderedJson mapping = parse_ordered_json_text(text, options.mapping);
  romface_gltf::GltfModel model;
  std::string model_error;
  if (!romface_gltf::load_gltf_model(options.model, model, model_error))
    throw DataError{model_error};
  const std::string profile_text = read_input_file(options.profile);
  desc.source_name = options.profile.c_str();
  if (romface_profile_load_memory(profile_text.data(), profile_text.size(), &desc, &handles.profile,
                                  &error) != ROMFACE_OK)
    throw DataError{error.message};

  const SuggestOptions registration = registration_options(options, mapping);
  const SuggestResult registered = register_profile(model, handles.profile, registration);
  std::vector<std::string> names;
  for (size_t m = 0; m < romface_profile_marker_count(handles.profile); ++m)
    names.push_back(romface_profile_marker_name(handles.profile, m));
  AttachResult result = attach_registered(model, names, registered.registered);
  result.how = registration_text(registered, registration);
  result.warnings = attach_warnings(model, result.markers, driven_bones(mapping),
                                    profile_stable_markers(profile_text, options.profile));
  if (registered.axes != registration.axes)
    result.warnings.push_back(
        "the landmarks turn the capture past 45 degrees from "
        "capture_to_model.axes: they may be wrong (the fit's: " +
        registered.axes[0] + "," + registered.axes[1] + "," + registered.axes[2] + ")");
  mapping["attachments"] = attachments_json(result);
  const std::string json = dump_mapping_json(mapping);
  require_rig(json, options.output, handles, model);
  outputs.write(options.output, json);
  outputs.commit();
  print_summary(options, result);
  return kExitOk;
}

const Registration registration(425, "mapping", [](CLI::App& app) {
  CLI::App& group = mapping_group(app);
  CLI::App* sub = group.add_subcommand(
      "attach", "Attach the profile's markers to the model's skin (the mapping's attachments)");
  sub->footer(
      "The profile's rest markers, in the mapping's capture_to_model axes and scale, are "
      "registered onto the model as `mapping suggest` registers them: by landmarks when there "
      "are 3 or more (the --landmark pairs, else the markers named as bones), else by the skin "
      "fit. Each goes to the nearest point of the skinned mesh's triangles: its rest position in "
      "model space (the skeleton roots' space) and its skin weights (its three vertices' "
      "blended, the 8 largest, summing to 1) are written as the mapping's \"attachments\", with "
      "the marker's distance and the RMS; everything else in the mapping is kept. Warnings: a "
      "marker more than 5 mm from the skin, and a marker (but the profile's stable ones) on "
      "skin no driven bone (nor a bone under one) moves. The written mapping loads and binds to "
      "the model's skeleton and the profile.");
  auto options = std::make_shared<AttachCommandOptions>();
  sub->add_option("mapping", options->mapping, "Mapping JSON (not modified)")->required();
  sub->add_option("--model", options->model, "Skinned glTF model")->required();
  sub->add_option("--profile", options->profile, "Performance profile JSON")->required();
  sub->add_option("-o,--output", options->output, "Mapping JSON to write")->required();
  add_registration_flags(*sub, options->registration);
  return Command{sub, [options] { return run_attach(*options); }};
});

}  // namespace
}  // namespace romface::cli
