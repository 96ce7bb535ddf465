// The designer's loop, headless (samples/viewer/mapping_tuner.h, the code the tuning panel
// calls): an edited limit rebuilds the rig on the same frame and moves that bone only; saving
// writes one changed line per edited value; undo gives the old pose back; a mapping broken on
// disk keeps the last good one solving and reports the file and JSON path; a good one reloads
// and keeps the play head; one changed on disk under unsaved edits waits for save or revert.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <romface/romface.h>

#include "gltf_model.h"
#include "mapping_tuner.h"
#include "runtime_host.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"
#include "viewer_options.h"

using namespace romface_viewer;
using romface_test::kSampleJawTrc;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;
using romface_test::read_text_file;

namespace {

const romface_test::TempDir kTmp("viewer_tuning");
constexpr double kOpen = 6.75;  // seconds: the jaw take's mouth is open
constexpr size_t kLevator = 7;  // levator05.L: in no constraint, moves with the mouth

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct Session {
  romface_gltf::GltfModel model;
  std::unique_ptr<RuntimeHost> host;
  MappingTuner tuner;
  std::string mapping;
  explicit Session(const std::string& name, const std::string& mapping_text = "") {
    std::string error;
    REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
    mapping = kTmp.file(name);
    write_file(mapping, mapping_text.empty() ? read_text_file(kSampleMapping) : mapping_text);
    ViewerOptions options;
    options.model_path = kSampleModel;
    options.profile_path = kSampleProfile;
    options.mapping_path = mapping;
    options.take_path = kSampleJawTrc;
    options.method = "rom";
    host = std::make_unique<RuntimeHost>(model);
    std::string warning;
    INFO(error);
    REQUIRE(host->open(options, warning, error));
    REQUIRE(tuner.open(*host, mapping, kSampleProfile, error));
    host->show_time(kOpen);
  }
  std::vector<romface_transform> poses() const { return host->driver().face(0).poses; }
  int joint(const std::string& bone) const { return model.find_joint(bone); }
};

bool same(const romface_transform& a, const romface_transform& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

double distance(const romface_transform& a, const romface_transform& b) {
  double d = 0.0;
  for (int i = 0; i < 3; ++i) d += std::fabs(double(a.translation[i]) - double(b.translation[i]));
  for (int i = 0; i < 4; ++i) d += std::fabs(double(a.rotation[i]) - double(b.rotation[i]));
  return d;
}

size_t changed_lines(const std::string& a, const std::string& b) {
  std::istringstream la(a), lb(b);
  std::string x, y;
  size_t changed = 0;
  while (std::getline(la, x) && std::getline(lb, y)) changed += x != y;
  return changed;
}

}  // namespace

TEST_CASE("tuning: an edited limit moves that bone only, saves as its lines, undoes to the old pose") {
  Session s("edit.mapping.json");
  REQUIRE(s.tuner.entry_bone(kLevator) == "levator05.L");
  const int joint = s.joint("levator05.L");
  REQUIRE(joint >= 0);
  const std::vector<romface_transform> before = s.poses();
  const double time = s.host->timeline().time();
  // Halve the range on every axis, as dragging the panel's sliders would.
  for (int axis = 0; axis < 3; ++axis)
    for (bool max : {false, true}) {
      const std::string pointer = "/bones/7/limits/" + std::string(max ? "max/" : "min/") +
                                  std::to_string(axis);
      REQUIRE(s.tuner.set_limit(kLevator, max, axis, 0.5 * *s.tuner.number(pointer)));
      INFO(s.tuner.error());
      REQUIRE(s.tuner.error().empty());
    }
  CHECK(s.host->timeline().time() == time);  // the play head stays
  const std::vector<romface_transform> after = s.poses();
  REQUIRE(after.size() == before.size());
  for (size_t bone = 0; bone < after.size(); ++bone) {
    INFO(s.model.joints[bone].name);
    if (int(bone) == joint) CHECK(distance(after[bone], before[bone]) > 1e-5);
    else CHECK(same(after[bone], before[bone]));
  }
  // Saved: the six edited numbers are the only lines that changed, and the file solves the same.
  std::string error;
  REQUIRE(s.tuner.save(error));
  CHECK_FALSE(s.tuner.modified());
  const std::string saved = read_text_file(s.mapping);
  CHECK(changed_lines(read_text_file(kSampleMapping), saved) == 6);
  Session again("again.mapping.json", saved);
  const std::vector<romface_transform> reloaded = again.poses();
  for (size_t bone = 0; bone < after.size(); ++bone) CHECK(same(reloaded[bone], after[bone]));
  // Per-bone undo, six times, gives the first pose back.
  for (int step = 0; step < 6; ++step) REQUIRE(s.tuner.undo_entry(kLevator));
  CHECK_FALSE(s.tuner.undo_entry(kLevator));
  const std::vector<romface_transform> undone = s.poses();
  for (size_t bone = 0; bone < undone.size(); ++bone) CHECK(same(undone[bone], before[bone]));
  CHECK(s.tuner.document().text() == read_text_file(kSampleMapping));
}

TEST_CASE("tuning: an edit the runtime refuses keeps the last good rig and names the JSON path") {
  Session s("refused.mapping.json");
  const std::vector<romface_transform> before = s.poses();
  // min above max on x.
  REQUIRE(s.tuner.set_limit(kLevator, false, 0, 0.01));
  INFO(s.tuner.error());
  CHECK(s.tuner.error().find("refused.mapping.json") != std::string::npos);
  CHECK(s.tuner.error().find("bones[7].limits") != std::string::npos);
  const std::vector<romface_transform> kept = s.poses();
  for (size_t bone = 0; bone < kept.size(); ++bone) CHECK(same(kept[bone], before[bone]));
  REQUIRE(s.tuner.undo());
  CHECK(s.tuner.error().empty());
}

TEST_CASE("tuning: hot reload keeps a broken file's last good mapping, then takes the fixed one") {
  Session s("reload.mapping.json");
  const std::vector<romface_transform> before = s.poses();
  const double time = s.host->timeline().time();
  const std::string original = read_text_file(kSampleMapping);
  // Saved in an editor with a min above its max: refused with the JSON path, the old rig solves.
  std::string broken = original;
  const std::string oris = "\"bone\": \"oris07.R\"";
  REQUIRE(broken.find(oris) != std::string::npos);
  const size_t min_at = broken.find("-0.003", broken.find(oris));
  broken.replace(min_at, 6, "0.0500");
  write_file(s.mapping, broken);
  CHECK(s.tuner.poll_files(true));
  INFO(s.tuner.error());
  CHECK(s.tuner.error().find("reload.mapping.json") != std::string::npos);
  CHECK(s.tuner.error().find("bones[3].limits") != std::string::npos);
  s.host->show_time(kOpen);
  for (size_t bone = 0; bone < before.size(); ++bone) CHECK(same(s.poses()[bone], before[bone]));
  // Half-typed: a syntax error with its line and column.
  write_file(s.mapping, original.substr(0, original.size() / 2));
  CHECK(s.tuner.poll_files(true));
  CHECK(s.tuner.error().rfind(s.mapping + ":", 0) == 0);
  // Fixed, with the levator's range halved on y: reloaded, the play head kept, that bone moved.
  std::string fixed = original;
  const std::string levator = "\"bone\": \"levator05.L\"";
  const size_t x_min = fixed.find("-0.005", fixed.find(levator));  // min: [-0.005, -0.005, ...]
  const size_t y_min = fixed.find("-0.005", x_min + 6);
  fixed.replace(y_min, 6, "-0.0025");
  write_file(s.mapping, fixed);
  CHECK(s.tuner.poll_files(true));
  CHECK(s.tuner.error().empty());
  CHECK(s.tuner.status().find("reloaded") != std::string::npos);
  CHECK(s.tuner.document().text() == fixed);
  CHECK(s.host->timeline().time() == time);
  const int joint = s.joint("levator05.L");
  const std::vector<romface_transform> after = s.poses();
  for (size_t bone = 0; bone < after.size(); ++bone)
    if (int(bone) != joint) CHECK(same(after[bone], before[bone]));
  // Without a change on disk nothing happens.
  CHECK_FALSE(s.tuner.poll_files());
}

TEST_CASE("tuning: a file changed on disk under unsaved edits keeps them until save or revert") {
  Session s("conflict.mapping.json");
  const std::string original = read_text_file(kSampleMapping);
  const std::string pointer = "/bones/7/limits/max/1";
  const double y_max = *s.tuner.number(pointer);
  REQUIRE(s.tuner.set_limit(kLevator, true, 1, 0.5 * y_max));
  const std::vector<romface_transform> edited = s.poses();
  // Another editor saves the file (the oris07.R entry's comment changed): not reloaded.
  std::string theirs = original;
  const size_t at = theirs.find("\"bone\": \"oris07.R\"");
  REQUIRE(at != std::string::npos);
  theirs.insert(at, "\"_comment\": \"edited elsewhere\", ");
  write_file(s.mapping, theirs);
  CHECK(s.tuner.poll_files(true));
  INFO(s.tuner.conflict());
  CHECK(s.tuner.conflict().find("conflict.mapping.json changed on disk while it has unsaved edits") !=
        std::string::npos);
  CHECK(s.tuner.error().empty());
  CHECK(s.tuner.modified());
  CHECK(*s.tuner.number(pointer) == 0.5 * y_max);  // the edit is kept, and still solves
  for (size_t bone = 0; bone < edited.size(); ++bone) CHECK(same(s.poses()[bone], edited[bone]));
  // Save: the edits win, the conflict is over.
  std::string error;
  REQUIRE(s.tuner.save(error));
  CHECK(s.tuner.conflict().empty());
  CHECK(read_text_file(s.mapping) == s.tuner.document().text());
  CHECK(read_text_file(s.mapping).find("edited elsewhere") == std::string::npos);
  // Again, and this time revert: the file's text, no edits, the file's pose.
  REQUIRE(s.tuner.set_limit(kLevator, true, 1, 0.25 * y_max));
  write_file(s.mapping, theirs);
  CHECK(s.tuner.poll_files(true));
  CHECK_FALSE(s.tuner.conflict().empty());
  REQUIRE(s.tuner.revert());
  CHECK(s.tuner.conflict().empty());
  CHECK_FALSE(s.tuner.modified());
  CHECK(s.tuner.document().text() == theirs);
  CHECK(*s.tuner.number(pointer) == y_max);
  Session fresh("conflict_fresh.mapping.json", theirs);
  const std::vector<romface_transform> reverted = s.poses(), expected = fresh.poses();
  for (size_t bone = 0; bone < expected.size(); ++bone) CHECK(same(reverted[bone], expected[bone]));
  // A file changed on disk while nothing is edited here still reloads at once.
  write_file(s.mapping, original);
  CHECK(s.tuner.poll_files(true));
  CHECK(s.tuner.conflict().empty());
  CHECK(s.tuner.document().text() == original);
}

TEST_CASE("tuning: smoothing is the solver's, rebuilt on the same frame, every bone") {
  Session s("smoothing.mapping.json");
  const std::vector<romface_transform> before = s.poses();
  romface_smoothing_desc smoothing = s.host->driver().smoothing();
  CHECK(smoothing.enabled == 0);
  smoothing.enabled = 1;
  smoothing.min_cutoff = 0.2f;  // heavy: the open jaw lags behind the chin
  std::string error;
  REQUIRE(s.host->set_smoothing(smoothing, error));
  const std::vector<romface_transform> smoothed = s.poses();
  const int jaw = s.joint("jaw");
  CHECK(distance(smoothed[size_t(jaw)], before[size_t(jaw)]) > 1e-4);
  smoothing.enabled = 0;
  REQUIRE(s.host->set_smoothing(smoothing, error));
  const std::vector<romface_transform> again = s.poses();
  for (size_t bone = 0; bone < again.size(); ++bone) CHECK(same(again[bone], before[bone]));
}
