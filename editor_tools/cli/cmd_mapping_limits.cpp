// `romface mapping limits MAPPING.json --model MODEL.glb --clip NAME -o OUT.json`: each mapped
// bone's limits from an artist-posed range-of-motion clip in the model (the thesis typed them by
// hand), everything else in the mapping kept.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "animation_sampler.h"
#include "cli_io.h"
#include "clip_limits.h"
#include "command.h"
#include "number_flags.h"
#include "gltf_model.h"
#include "json_input.h"
#include "mapping_json.h"
#include "output_set.h"
#include "romface/romface.h"

namespace romface::cli {
namespace {

struct LimitsOptions {
  std::string mapping;
  std::string model;
  std::string clip;
  std::string output;
  double margin_percent = 0.0;
  double rate_hz = 240.0;
};

// Throws DataError with the runtime's message if `text` is not a mapping the runtime loads.
void require_runtime_load(const std::string& text, const std::string& source,
                          const std::string& what) {
  romface_load_desc desc{};
  desc.source_name = source.c_str();
  romface_mapping* mapping = nullptr;
  romface_error error{};
  if (romface_mapping_load_memory(text.data(), text.size(), &desc, &mapping, &error) != ROMFACE_OK)
    throw DataError{what + error.message};
  romface_mapping_destroy(mapping);
}

int run_limits(const LimitsOptions& options) {
  OutputSet outputs({options.mapping, options.model});
  outputs.add(options.output);
  const std::string text = read_input_file(options.mapping);
  require_runtime_load(text, options.mapping, "");
  const OrderedJson mapping = parse_ordered_json_text(text, options.mapping);

  romface_gltf::GltfModel model;
  std::string model_error;
  if (!romface_gltf::load_gltf_model(options.model, model, model_error))
    throw DataError{model_error};
  const int clip_index = romface_gltf::find_animation(model, options.clip);
  if (clip_index < 0) {
    std::vector<std::string> names;
    std::string list;
    for (const romface_gltf::Animation& a : model.animations) {
      names.push_back(a.name);
      list += (list.empty() ? "" : ", ") + in_quotes(a.name);
    }
    throw DataError{
        options.model + ": no animation clip " + in_quotes(options.clip) +
        did_you_mean(options.clip, names) +
        (names.empty() ? std::string(" (the model has no animations)") : " (clips: " + list + ")")};
  }
  const romface_gltf::Animation& clip = model.animations[size_t(clip_index)];

  ClipLimitsOptions clip_options;
  clip_options.margin_percent = options.margin_percent;
  clip_options.rate_hz = options.rate_hz;
  const ClipLimitsResult result =
      derive_limits_from_clip(mapping, model, clip, clip_options, options.mapping);
  const std::string json = dump_mapping_json(result.mapping);
  require_runtime_load(json, options.output, "the derived mapping does not load: ");
  outputs.write(options.output, json);
  outputs.commit();

  for (const std::string& line : result.report) std::printf("%s\n", line.c_str());
  std::printf(
      "wrote %s: clip %s sampled %zu times; %zu bone%s changed, %zu not moved by the "
      "clip (limits kept)\n",
      options.output.c_str(), in_quotes(clip.name).c_str(), result.sample_count,
      result.changed_bones, result.changed_bones == 1 ? "" : "s", result.unmoved_bones);
  return kExitOk;
}

const Registration registration(420, "mapping", [](CLI::App& app) {
  CLI::App& group = mapping_group(app);
  CLI::App* sub = group.add_subcommand(
      "limits", "Derive each mapped bone's limits from a range-of-motion clip in the model");
  sub->footer(
      "The clip is sampled at every key time and on a uniform grid (--rate). Per mapped bone: "
      "position limits from the local translation offsets from rest (local limits) or the "
      "model-space positions (model limits), min/max per axis; rotation channels from the angle "
      "about the channel's axis (swing-twist decomposition of the local rotation relative to "
      "rest), min/max in degrees. Ranges always contain the rest pose. Bones the clip does not "
      "move keep their limits. Everything else in the mapping, comments included, is kept.");
  auto options = std::make_shared<LimitsOptions>();
  sub->add_option("mapping", options->mapping, "Mapping JSON (not modified)")->required();
  sub->add_option("--model", options->model, "glTF model holding the clip")->required();
  sub->add_option("--clip", options->clip, "Animation clip: its name or index")->required();
  sub->add_option("-o,--output", options->output, "Mapping JSON to write")->required();
  real_number(sub->add_option("--margin", options->margin_percent,
                              "Widen every range by PERCENT of itself on each side")
                  ->type_name("PERCENT")
                  ->capture_default_str(),
              0.0, 1000.0);
  real_number(
      sub->add_option("--rate", options->rate_hz, "Uniform sampling rate on top of the key times")
          ->type_name("HZ")
          ->capture_default_str(),
      0.0, 10000.0, true);
  return Command{sub, [options] { return run_limits(*options); }};
});

}  // namespace
}  // namespace romface::cli
