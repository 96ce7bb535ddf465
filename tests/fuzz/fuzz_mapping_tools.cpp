// libFuzzer target: the editor tools' readers of a mapping's JSON (beyond the runtime's loader,
// which fuzz_json_loaders covers), against the bundled MakeHuman head and the AnimFace profile
// (samples/data, loaded once): any bytes, as a mapping file,
//  1. checked as `romface mapping check` does (check_mapping_text: the runtime's checker with
//     the model's skeleton and the profile, then the tool's lint on the JSON): every problem has a
//     message;
//  2. when the runtime loads it: read as JSON and given limits from a range-of-motion clip as
//     `romface mapping limits` does (derive_limits_from_clip; the clip moves every joint), whose
//     result must load in the runtime again; and, for one input in 32 (the model and profile are
//     read from their files each time, as bake does), loaded for `bake`
//     (load_bake_rig: the mapping JSON's drives) and a short take solved (solve_take).
// A failure is a DataError with a message; any other exception is a crash. Seeds: the mappings
// of tests/data and samples/data (make_seeds.sh).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "bake.h"
#include "cli_io.h"
#include "clip_limits.h"
#include "errors.h"
#include "fuzz_support.h"
#include "gltf_model.h"
#include "mapping_check.h"
#include "mapping_json.h"
#include "runtime_skeleton.h"

namespace tools = romface::tools;
namespace pipeline = romface::pipeline;
namespace gltf = romface_gltf;

namespace {

const char* kModel = "samples/data/makehuman/makehuman_head_default_rig.glb";
const char* kProfile = "samples/data/animface.profile.json";

// Every joint turns 10 degrees about x and moves 5 mm along y and back over 0.1 s.
gltf::Animation clip_moving_every_joint(const gltf::GltfModel& model) {
  gltf::Animation clip;
  clip.name = "rom";
  clip.duration = 0.1f;
  for (const gltf::Joint& joint : model.joints) {
    const gltf::LocalTransform& rest = joint.rest_local;
    gltf::AnimationChannel move;
    move.target_node = joint.node;
    move.path = gltf::AnimationPath::translation;
    move.times = {0.0f, 0.05f, 0.1f};
    move.components_per_key = 3;
    for (float dy : {0.0f, 0.005f, 0.0f})
      move.values.insert(move.values.end(),
                         {rest.translation.x, rest.translation.y + dy, rest.translation.z});
    clip.channels.push_back(move);
    gltf::AnimationChannel turn;
    turn.target_node = joint.node;
    turn.path = gltf::AnimationPath::rotation;
    turn.times = move.times;
    turn.components_per_key = 4;
    const glm::quat tilt = glm::angleAxis(glm::radians(10.0f), glm::vec3(1, 0, 0));
    for (const glm::quat& q : {rest.rotation, rest.rotation * tilt, rest.rotation})
      turn.values.insert(turn.values.end(), {q.x, q.y, q.z, q.w});
    clip.channels.push_back(turn);
  }
  return clip;
}

struct Fixture {
  Fixture() : skeleton(load_model(model)), clip(clip_moving_every_joint(model)) {
    pipeline::set_thread_count(1);
    romface_error error;
    if (romface_profile_load_file(romface::fuzz::source_path(kProfile).c_str(), nullptr, &profile,
                                  &error) != ROMFACE_OK)
      romface::fuzz::fail_at("profile", __LINE__, error.message);
  }
  ~Fixture() { romface_profile_destroy(profile); }
  static const gltf::GltfModel& load_model(gltf::GltfModel& model) {
    std::string error;
    if (!gltf::load_gltf_model(romface::fuzz::source_path(kModel), model, error))
      romface::fuzz::fail_at("model", __LINE__, error);
    return model;
  }
  gltf::GltfModel model;
  gltf::RuntimeSkeleton skeleton;
  gltf::Animation clip;
  romface_profile* profile = nullptr;
  romface::fuzz::ScratchDir scratch;
};

bool runtime_loads(const std::string& text, std::string* message) {
  romface_mapping* mapping = nullptr;
  romface_error error;
  const bool ok = romface_mapping_load_memory(text.data(), text.size(), nullptr, &mapping,
                                              &error) == ROMFACE_OK;
  if (!ok && message) *message = error.message;
  romface_mapping_destroy(mapping);
  return ok;
}

void mapping_limits(const Fixture& f, const std::string& text) {
  const pipeline::OrderedJson mapping = pipeline::OrderedJson::parse(text);
  pipeline::ClipLimitsOptions options;
  options.margin_percent = 5.0;
  try {
    const pipeline::ClipLimitsResult result =
        pipeline::derive_limits_from_clip(mapping, f.model, f.clip, options, "fuzz.mapping.json");
    const std::string derived = pipeline::dump_mapping_json(result.mapping);
    std::string message;
    FUZZ_CHECK_MSG(runtime_loads(derived, &message), message);
  } catch (const pipeline::DataError& e) {
    FUZZ_CHECK(!e.message.empty());
  }
}

void bake(Fixture& f, const std::uint8_t* data, std::size_t size) {
  pipeline::BakeSettings settings;
  settings.profile_path = romface::fuzz::source_path(kProfile);
  settings.mapping_path = f.scratch.write("fuzz.mapping.json", data, size);
  settings.model_path = romface::fuzz::source_path(kModel);
  try {
    const pipeline::BakeRig rig = pipeline::load_bake_rig(settings);
    tools::Take take;
    for (std::size_t m = 0; m < romface_profile_marker_count(f.profile); ++m)
      take.marker_names.push_back(romface_profile_marker_name(f.profile, m));
    take.data_rate_hz = take.camera_rate_hz = 60.0;
    take.frame_numbers = {1, 2, 3};
    take.times = {0.0, 1.0 / 60.0, 2.0 / 60.0};
    take.resize(3, take.marker_names.size());
    for (std::size_t m = 0; m < take.marker_count(); ++m) {
      float rest[3], lo[3], hi[3];
      romface_profile_marker_range(f.profile, m, rest, lo, hi);
      for (std::size_t a = 0; a < 3; ++a) {
        take.position(0, m)[a] = double(lo[a]);
        take.position(1, m)[a] = double(rest[a]);
        take.position(2, m)[a] = double(hi[a]);
      }
    }
    const pipeline::RigMarkerRemap remap = pipeline::remap_rig_markers(rig, take, "fuzz.take");
    const pipeline::BakeResult result = pipeline::solve_take(rig, take, remap, "fuzz.take", "fuzz");
    for (const gltf::BakedChannel& channel : result.animation.channels)
      for (float v : channel.values) FUZZ_CHECK(std::isfinite(v));
  } catch (const pipeline::DataError& e) {
    FUZZ_CHECK(!e.message.empty());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    romface::cli::CheckOptions options;
    options.skeleton = &f.skeleton.desc();
    options.profile = f.profile;
    options.verbose = (size & 1) != 0;
    for (const romface::cli::Problem& problem :
         romface::cli::check_mapping_text(text, "fuzz.mapping.json", options))
      FUZZ_CHECK(!problem.message.empty());
    if (!runtime_loads(text, nullptr)) return 0;
    mapping_limits(f, text);
    if ((size & 31) == 0) bake(f, data, size);
  } catch (...) {
    romface::fuzz::unexpected_exception("mapping tools");
  }
  return 0;
}
