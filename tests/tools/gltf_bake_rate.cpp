// A baked animation carries the take's frame rate: glTF times are seconds, and the tools that
// import a bake (Blender, Maya, an engine's importer) want the rate to put keys on frames.
// romface writes it as the animation's extras {"frameRate": Hz, "frameCount": N} and reads it
// back into romface_gltf::Animation::frame_rate_hz.
#include <catch2/catch.hpp>

#include <tiny_gltf.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "gltf_bake.h"
#include "gltf_model.h"
#include "sample_data.h"
#include "temp_dir.h"

namespace gltf = romface_gltf;
using romface_test::kSampleModel;

namespace {

const romface_test::TempDir kTmp("gltf_bake_rate");

// The bundled head with a three-key animation on its first joint at `rate` Hz.
struct Baked {
  tinygltf::Model model;
  bool added = false;
  std::string error;
  explicit Baked(double rate) {
    REQUIRE(gltf::read_gltf(kSampleModel, model, error));
    gltf::GltfModel skeleton;
    REQUIRE(gltf::read_gltf_skeleton(model, skeleton, error));
    gltf::BakedAnimation animation;
    animation.name = "take";
    animation.times = {0.0f, 1.0f / 60.0f, 2.0f / 60.0f};
    animation.frame_rate_hz = rate;
    animation.channels.push_back(
        {skeleton.joints[0].node, gltf::BakedPath::translation, {0, 0, 0, 0, 1, 0, 0, 2, 0}});
    added = gltf::add_baked_animation(model, animation, error);
  }
};

gltf::GltfModel reload(const tinygltf::Model& model, const std::string& name) {
  const std::string path = kTmp.file(name);
  const std::string bytes = gltf::glb_bytes(model);
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  gltf::GltfModel loaded;
  std::string error;
  INFO(error);
  REQUIRE(gltf::load_gltf_model(path, loaded, error));
  return loaded;
}

}  // namespace

TEST_CASE("gltf bake: the frame rate goes into the animation's extras and back", "[gltf][bake]") {
  Baked baked(60.0);
  REQUIRE(baked.added);
  const tinygltf::Value& extras = baked.model.animations.back().extras;
  REQUIRE(extras.IsObject());
  CHECK(extras.Get("frameRate").GetNumberAsDouble() == 60.0);
  CHECK(extras.Get("frameCount").GetNumberAsInt() == 3);
  const gltf::GltfModel loaded = reload(baked.model, "rate60.glb");
  REQUIRE(loaded.animations.size() == 1);
  CHECK(loaded.animations[0].frame_rate_hz == 60.0);
  // A rate that is not whole survives as it is (119.88 Hz: NTSC doubled).
  Baked ntsc(119.88);
  REQUIRE(ntsc.added);
  CHECK(reload(ntsc.model, "rate119.glb").animations[0].frame_rate_hz == 119.88);
}

TEST_CASE("gltf bake: no rate means no extras, and a rate that is not one is refused", "[gltf][bake]") {
  Baked none(0.0);
  REQUIRE(none.added);
  CHECK(none.model.animations.back().extras.Type() == tinygltf::NULL_TYPE);
  CHECK(reload(none.model, "norate.glb").animations[0].frame_rate_hz == 0.0);
  for (double bad : {-60.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    Baked refused(bad);
    CHECK_FALSE(refused.added);
    CHECK(refused.error.find("frame rate") != std::string::npos);
    CHECK(refused.error.find("is not a rate") != std::string::npos);
  }
}

TEST_CASE("gltf bake: extras that are not a usable rate read as no rate", "[gltf][bake]") {
  for (const tinygltf::Value& extras :
       {tinygltf::Value(tinygltf::Value::Object{{"frameRate", tinygltf::Value(std::string("60"))}}),
        tinygltf::Value(tinygltf::Value::Object{{"frameRate", tinygltf::Value(-1.0)}}),
        tinygltf::Value(tinygltf::Value::Object{{"frameRate", tinygltf::Value(0)}}),
        tinygltf::Value(tinygltf::Value::Object{{"fps", tinygltf::Value(60.0)}}),
        tinygltf::Value(std::string("frameRate=60"))}) {
    Baked baked(60.0);
    REQUIRE(baked.added);
    baked.model.animations.back().extras = extras;
    CHECK(reload(baked.model, "odd.glb").animations[0].frame_rate_hz == 0.0);
  }
  // A whole number is a rate too (JSON writers drop the ".0").
  Baked whole(60.0);
  whole.model.animations.back().extras =
      tinygltf::Value(tinygltf::Value::Object{{"frameRate", tinygltf::Value(120)}});
  CHECK(reload(whole.model, "whole.glb").animations[0].frame_rate_hz == 120.0);
}
