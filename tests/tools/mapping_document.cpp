// The mapping document the viewer's tuning panel edits (editor_tools/pipeline/mapping_document.h):
// every mapping of the tests and the bundled one saves byte for byte when nothing changed; an
// edit changes only its value's text (one line of the bundled mapping); inserted keys follow the
// layout; undo and redo, whole-file and per bone, restore the bytes exactly.
#include <catch2/catch.hpp>

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "errors.h"
#include "mapping_document.h"
#include "run_process.h"
#include "sample_data.h"

using romface::pipeline::DataError;
using romface::pipeline::MappingDocument;
using romface_test::kSampleMapping;
using romface_test::read_text_file;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The lines of `b` that differ from `a`'s (same line count required).
std::vector<std::string> changed_lines(const std::string& a, const std::string& b) {
  const std::vector<std::string> la = lines_of(a), lb = lines_of(b);
  std::vector<std::string> changed;
  REQUIRE(la.size() == lb.size());
  for (size_t i = 0; i < la.size(); ++i)
    if (la[i] != lb[i]) changed.push_back(lb[i]);
  return changed;
}

std::vector<std::string> all_mappings() {
  std::vector<std::string> files = {kSampleMapping};
  for (const auto& entry : std::filesystem::recursive_directory_iterator(ROMFACE_TEST_DATA_DIR)) {
    if (entry.path().extension() != ".json" ||
        entry.path().parent_path().filename() == "fuzz-regressions")
      continue;  // the fuzzers' finds are bad files on purpose
    const std::string text = read_text_file(entry.path().string());
    const nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
    if (!json.is_discarded() && json.is_object() && json.contains("bones"))
      files.push_back(entry.path().string());
  }
  return files;
}

}  // namespace

TEST_CASE("mapping document: every mapping saves byte for byte when nothing changed",
          "[mapping][document]") {
  const std::vector<std::string> files = all_mappings();
  REQUIRE(files.size() >= 8);
  size_t refused = 0;
  for (const std::string& file : files) {
    INFO(file);
    const std::string original = read_text_file(file);
    std::unique_ptr<MappingDocument> opened;
    try {
      opened = std::make_unique<MappingDocument>(original, file);
    } catch (const DataError& e) {
      // Only a key twice in one object (mapping-cases/duplicate_key), which the runtime refuses too.
      CHECK(e.message.find("appears twice in the same object") != std::string::npos);
      ++refused;
      continue;
    }
    MappingDocument& doc = *opened;
    CHECK(doc.text() == original);
    CHECK_FALSE(doc.modified());
    // Setting a number to the value it has (whatever its spelling) changes nothing.
    if (doc.number("/version")) CHECK_FALSE(doc.set_number("/version", *doc.number("/version")));
    // An edit and its undo give the bytes back.
    if (doc.value_text("/name")) {
      CHECK(doc.set_string("/name", "tuned"));
      CHECK(doc.modified());
      CHECK(nlohmann::json::parse(doc.text()).at("name") == "tuned");
      CHECK(doc.undo());
      CHECK(doc.text() == original);
      CHECK(doc.redo());
      CHECK(doc.undo());
    }
    CHECK(doc.text() == original);
  }
  CHECK(refused == 1);
}

TEST_CASE("mapping document: an edited limit changes one line of the bundled mapping",
          "[mapping][document]") {
  const std::string original = read_text_file(kSampleMapping);
  MappingDocument doc(original, kSampleMapping);
  REQUIRE(doc.string("/bones/1/bone") == std::string("oris01"));
  REQUIRE(doc.number("/bones/1/limits/max/1") == Approx(0.004));
  CHECK(doc.set_number("/bones/1/limits/max/1", 0.0065));
  const std::vector<std::string> changed = changed_lines(original, doc.text());
  REQUIRE(changed.size() == 1);
  CHECK(changed[0] == "          0.0065,");
  // Everything else parses as before, comments and key order included.
  nlohmann::ordered_json before = nlohmann::ordered_json::parse(original);
  const nlohmann::ordered_json after = nlohmann::ordered_json::parse(doc.text());
  before["bones"][1]["limits"]["max"][1] = 0.0065;
  CHECK(after == before);
  CHECK(after.dump() == before.dump());  // the same order
}

TEST_CASE("mapping document: an inserted key takes its object's layout, and undo removes it",
          "[mapping][document]") {
  const std::string original = read_text_file(kSampleMapping);
  MappingDocument doc(original, kSampleMapping);
  CHECK_FALSE(doc.value_text("/bones/2/gain"));
  CHECK(doc.set_number("/bones/2/gain", 1.25));
  CHECK(doc.number("/bones/2/gain") == Approx(1.25));
  const std::string with_gain = doc.text();
  CHECK(with_gain.find("      },\n      \"gain\": 1.25\n    }") != std::string::npos);
  CHECK(doc.set("/bones/2/saturation", R"({"type": "soft", "knee": 0.8})"));
  CHECK(nlohmann::json::parse(doc.text())["bones"][2]["saturation"]["knee"] == 0.8);
  CHECK(doc.undo());
  CHECK(doc.text() == with_gain);
  CHECK(doc.undo());
  CHECK(doc.text() == original);
  // Removing a member takes its separator with it; undo puts the bytes back.
  CHECK(doc.remove("/bones/0/_comment"));
  CHECK_FALSE(nlohmann::json::parse(doc.text())["bones"][0].contains("_comment"));
  CHECK(doc.remove("/description"));
  CHECK(nlohmann::json::parse(doc.text()).contains("method"));
  CHECK(doc.undo());
  CHECK(doc.undo());
  CHECK(doc.text() == original);
  CHECK_FALSE(doc.remove("/bones/0/no_such_key"));
  // One-line objects get one-line insertions; empty ones their first member.
  MappingDocument small(R"({"format": "romface.mapping", "version": 1, "bones": [{}]})", "s.json");
  CHECK(small.set_number("/bones/0/gain", 2));
  CHECK(small.set_string("/bones/0/bone", "jaw"));
  CHECK(small.text() == R"({"format": "romface.mapping", "version": 1, "bones": [{"gain": 2.0, "bone": "jaw"}]})");
}

TEST_CASE("mapping document: per-bone undo and redo leave the other bones' edits",
          "[mapping][document]") {
  const std::string original = read_text_file(kSampleMapping);
  MappingDocument doc(original, kSampleMapping);
  CHECK(doc.set_number("/bones/1/limits/min/0", -0.005));
  CHECK(doc.set_number("/bones/2/limits/min/0", -0.006));
  CHECK(doc.set_number("/bones/1/limits/max/0", 0.005));
  CHECK(doc.can_undo_bone(1));
  CHECK_FALSE(doc.can_undo_bone(3));
  CHECK(doc.undo_bone(1));  // bone 1's last edit (max), not bone 2's
  CHECK(doc.number("/bones/1/limits/max/0") == Approx(0.003));
  CHECK(doc.number("/bones/1/limits/min/0") == Approx(-0.005));
  CHECK(doc.number("/bones/2/limits/min/0") == Approx(-0.006));
  CHECK(doc.undo_bone(1));
  CHECK(doc.number("/bones/1/limits/min/0") == Approx(-0.003));
  CHECK_FALSE(doc.undo_bone(1));
  CHECK(doc.can_redo_bone(1));
  CHECK(doc.redo_bone(1));
  CHECK(doc.number("/bones/1/limits/min/0") == Approx(-0.005));
  CHECK(doc.undo_bone(1));
  CHECK(doc.undo_bone(2));
  CHECK(doc.text() == original);
  // A new edit clears what could be redone.
  CHECK(doc.can_redo());
  CHECK(doc.set_number("/bones/3/limits/min/2", -0.001));
  CHECK_FALSE(doc.can_redo());
  doc.mark_saved();
  CHECK_FALSE(doc.modified());
  // A slider dragged over frames: merged edits of one pointer undo in one step.
  const std::string dragged_from = doc.text();
  CHECK(doc.set_number("/bones/4/limits/max/2", 0.0041));
  CHECK(doc.set_number("/bones/4/limits/max/2", 0.0042, true));
  CHECK(doc.set_number("/bones/4/limits/max/2", 0.0043, true));
  CHECK(doc.number("/bones/4/limits/max/2") == Approx(0.0043));
  CHECK(doc.undo());
  CHECK(doc.text() == dragged_from);
  CHECK(doc.redo());
  CHECK(doc.number("/bones/4/limits/max/2") == Approx(0.0043));
  // Not merged across pointers.
  CHECK(doc.set_number("/bones/4/limits/min/2", -0.005, true));
  CHECK(doc.undo());
  CHECK(doc.number("/bones/4/limits/max/2") == Approx(0.0043));
}

TEST_CASE("mapping document: a file with a UTF-8 byte order mark edits and keeps it",
          "[mapping][document]") {
  const std::string original = "\xEF\xBB\xBF" + read_text_file(kSampleMapping);
  MappingDocument doc(original, kSampleMapping);
  CHECK(doc.set_number("/bones/1/limits/max/1", 0.0065));
  CHECK(doc.text().rfind("\xEF\xBB\xBF{", 0) == 0);
  CHECK(doc.number("/bones/1/limits/max/1") == Approx(0.0065));
  CHECK(doc.undo());
  CHECK(doc.text() == original);
}

TEST_CASE("mapping document: bad edits and bad files are refused by name", "[mapping][document]") {
  MappingDocument doc(read_text_file(kSampleMapping), "m.json");
  const auto message = [&](auto&& edit) {
    try {
      edit();
    } catch (const DataError& e) {
      return e.message;
    }
    return std::string("no error");
  };
  CHECK(message([&] { doc.set_number("/bones/99/gain", 1.0); }) ==
        "m.json: /bones/99/gain: no object or array holds it");
  CHECK(message([&] { doc.set("/bones/0/gain", "1.2.3"); }) ==
        "m.json: /bones/0/gain: 1.2.3 is not a JSON value");
  CHECK(message([&] { doc.set_number("/bones/0/gain", std::nan("")); }).find("is not a number") !=
        std::string::npos);
  CHECK(message([&] { doc.set_number("/bones/1/limits/min/7", 1.0); }).find("no such array entry") !=
        std::string::npos);
  CHECK(message([&] { MappingDocument("[1, 2]", "list.json"); }) ==
        "list.json: the mapping is not a JSON object");
  CHECK(message([&] { MappingDocument("{\"a\": ", "cut.json"); }).rfind("cut.json:1:", 0) == 0);
  // A key twice in one object: the runtime refuses the file, and an edit would have two places.
  CHECK(message([&] { MappingDocument("{\"bones\": [{\"gain\": 1, \"gain\": 2}]}", "d.json"); }) ==
        "d.json: bones[0].gain: key \"gain\" appears twice in the same object");
}

TEST_CASE("mapping document: fuzz_mapping_document's find, a duplicated key, is refused by name",
          "[mapping][document]") {
  // Found by the fuzzer (reduced): "version" twice at the top; removing it left the other one, so
  // the edit did not do what it said.
  const std::string path = std::string(ROMFACE_TEST_DATA_DIR) + "/fuzz-regressions/mapping_document_duplicate_key.json";
  try {
    MappingDocument doc(read_text_file(path), path);
    FAIL("the document was accepted");
  } catch (const DataError& e) {
    CHECK(e.message == path + ": version: key \"version\" appears twice in the same object");
  }
}
