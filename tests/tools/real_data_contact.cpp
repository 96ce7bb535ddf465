// Real data, lips that never cross: the bundled jaw take (samples/data, cleaned .take) solved with
// the bundled AnimFace profile and MakeHuman mapping on the MakeHuman head's skeleton. Measured
// in model space along each contact's axis, no frame has an upper lip bone below its lower pair
// plus the gap; the same mapping without its constraints shows how many frames crossed before.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gltf_model.h"
#include "runtime_skeleton.h"
#include "sample_data.h"
#include "test_rigs.h"

using romface_test::json;
using romface_test::kSampleData;
using romface_test::kSampleJawTake;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;

namespace {


std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Contact {
  int upper = -1, lower = -1, axis = 1;
  double sign = 1.0, gap = 0.0;
  std::string name;
};

struct Crossings {
  size_t frames = 0;           // frames where some pair crossed
  std::vector<size_t> per_pair;
  std::vector<double> worst;   // most negative (upper - lower - gap), metres
  size_t constrained_frames = 0;
};

// Solves every frame of the take with `mapping_doc` and counts the frames where a pair of
// `contacts` crossed (beyond 1e-6 m).
Crossings solve_take(const json& mapping_doc, const std::vector<Contact>& contacts,
                     const romface_skeleton_desc& skeleton) {
  romface_test::Profile profile;
  romface_test::Mapping mapping;
  romface_test::Rig rig;
  romface_test::Solver solver;
  romface_take* take = nullptr;
  romface_error err{};
  REQUIRE(romface_profile_load_file(kSampleProfile.c_str(), nullptr, &profile.p, &err) == ROMFACE_OK);
  REQUIRE(romface_test::load_mapping(mapping_doc, &mapping.m, &err) == ROMFACE_OK);
  INFO(err.message);
  REQUIRE(romface_rig_create(profile.p, mapping.m, &skeleton, nullptr, &rig.r, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &err) == ROMFACE_OK);
  REQUIRE(romface_take_load_file(kSampleJawTake.c_str(), nullptr, &take, &err) == ROMFACE_OK);
  std::vector<int32_t> remap(romface_rig_marker_count(rig.r));
  REQUIRE(romface_take_bind_rig(take, rig.r, remap.data()) == remap.size());
  const uint32_t flags =
      (romface_take_flags(take) & ROMFACE_TAKE_CLEANED) ? ROMFACE_FRAME_CLEANED : ROMFACE_FRAME_RAW;
  std::vector<float> markers(3 * remap.size());
  std::vector<romface_transform> poses(skeleton.bone_count);
  const std::vector<int32_t> parents(skeleton.parents, skeleton.parents + skeleton.bone_count);
  Crossings result;
  result.per_pair.assign(contacts.size(), 0);
  result.worst.assign(contacts.size(), 1e9);
  for (size_t f = 0; f < romface_take_frame_count(take); ++f) {
    const double time = romface_take_frame_time(take, f);
    REQUIRE(romface_take_sample_remapped(take, time, remap.data(), markers.data(), remap.size()) ==
            ROMFACE_OK);
    romface_frame frame{markers.data(), remap.size(), time, flags};
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    romface_frame_info info;
    romface_solver_frame_info(solver.s, &info);
    result.constrained_frames += info.constrained_bones > 0 ? 1 : 0;
    const std::vector<glm::dmat4> model = romface_test::compose(parents, poses);
    bool crossed = false;
    for (size_t c = 0; c < contacts.size(); ++c) {
      const Contact& k = contacts[c];
      const double above = k.sign * (model[size_t(k.upper)][3][k.axis] -
                                     model[size_t(k.lower)][3][k.axis]) - k.gap;
      if (above < result.worst[c]) result.worst[c] = above;
      if (above < -1e-6) {
        ++result.per_pair[c];
        crossed = true;
      }
    }
    result.frames += crossed ? 1 : 0;
  }
  romface_take_destroy(take);
  return result;
}

}  // namespace

TEST_CASE("jaw take: no lip bone crosses its pair once the mapping's contacts are resolved",
          "[real][contact]") {
  romface_gltf::GltfModel model;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
  const romface_gltf::RuntimeSkeleton skeleton(model);
  const romface_skeleton_desc& desc = skeleton.desc();
  const json mapping = json::parse(read_text(kSampleMapping));
  REQUIRE(mapping.contains("constraints"));
  std::vector<Contact> contacts;
  for (const json& c : mapping["constraints"]) {
    Contact k;
    for (size_t b = 0; b < desc.bone_count; ++b) {
      if (c["upper"] == desc.bone_names[b]) k.upper = int(b);
      if (c["lower"] == desc.bone_names[b]) k.lower = int(b);
    }
    REQUIRE(k.upper >= 0);
    REQUIRE(k.lower >= 0);
    const std::string axis = c["axis"];
    k.sign = axis[0] == '-' ? -1.0 : 1.0;
    k.axis = axis[1] - 'x';
    k.gap = c.value("gap", 0.0);
    k.name = c["upper"].get<std::string>() + " over " + c["lower"].get<std::string>();
    contacts.push_back(k);
  }
  REQUIRE(contacts.size() == 3);  // the lip centres and both sides

  json without = mapping;
  without.erase("constraints");
  const Crossings before = solve_take(without, contacts, desc);
  const Crossings after = solve_take(mapping, contacts, desc);
  std::printf("jaw take, lips crossing (upper below lower + gap): %zu frames without the "
              "constraints, %zu with them (%zu frames resolved a contact)\n",
              before.frames, after.frames, after.constrained_frames);
  for (size_t c = 0; c < contacts.size(); ++c)
    std::printf("  %s: %zu frames crossed before (worst %.5f m), %zu after (worst %.5f m)\n",
                contacts[c].name.c_str(), before.per_pair[c], before.worst[c], after.per_pair[c],
                after.worst[c]);
  WARN("lips crossing on the jaw take: " << before.frames << " frames before the constraints, "
                                         << after.frames << " after");
  CHECK(after.frames == 0);
  for (size_t c = 0; c < contacts.size(); ++c) CHECK(after.worst[c] >= -1e-6);
  CHECK(before.frames > 0);  // the bundled gaps matter on this take
  CHECK(after.constrained_frames >= before.frames);
}
