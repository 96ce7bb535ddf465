// Hostile JSON nesting in the runtime's loaders and checkers: arrays and objects nested deeper than
// 1000 levels are refused with ROMFACE_ERROR_JSON_SYNTAX at the line and column of the bracket
// that opens level 1001, and 10^5 or 10^6 levels come back at once (the path-tracking parser used
// to copy every level's path: 40,000 levels took 18 s and 2.9 GB; a quadratic parser would not
// finish these tests). Exactly 1000 levels still load; brackets in strings do not count; the
// paths of duplicate keys and overflowing numbers deep inside are still exact.
#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "romface/romface.h"
#include "sample_data.h"
#include "test_check.h"

using romface_test::kJsonTooDeep;

namespace {

const std::string kMapping =
    std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/thesis_appendix_b.mapping.json";
const std::string kProfile =
    std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/facerobot.profile.json";

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `file` (a JSON object) with `member` ("\"extras\": ...") as its first member.
std::string with_first_member(const std::string& file, const std::string& member) {
  REQUIRE(file.at(0) == '{');
  return "{" + member + "," + file.substr(1);
}

std::string repeat(const std::string& piece, size_t count) {
  std::string out;
  out.reserve(piece.size() * count);
  for (size_t i = 0; i < count; ++i) out += piece;
  return out;
}

struct Result {
  romface_result code;
  romface_error error;
};

enum class Kind { mapping, profile };
const char* name_of(Kind kind) {
  return kind == Kind::mapping ? "face.mapping.json" : "actor.profile.json";
}

// Loads `text` as a mapping or a profile; the checker of the same kind must agree.
Result load(Kind kind, const std::string& text) {
  romface_load_desc desc{};
  desc.source_name = name_of(kind);
  Result r{};
  std::memset(&r.error, 0x5a, sizeof r.error);
  romface_check_desc check{};
  check.source_name = desc.source_name;
  if (kind == Kind::mapping) {
    romface_mapping* mapping = nullptr;
    r.code = romface_mapping_load_memory(text.data(), text.size(), &desc, &mapping, &r.error);
    romface_mapping_destroy(mapping);
    romface_test::expect_check_agrees(r.code, r.error, [&](romface_problem_fn fn, void* user) {
      return romface_mapping_check_memory(text.data(), text.size(), &check, fn, user);
    });
  } else {
    romface_profile* profile = nullptr;
    r.code = romface_profile_load_memory(text.data(), text.size(), &desc, &profile, &r.error);
    romface_profile_destroy(profile);
    romface_test::expect_check_agrees(r.code, r.error, [&](romface_problem_fn fn, void* user) {
      return romface_profile_check_memory(text.data(), text.size(), &check, fn, user);
    });
  }
  return r;
}

void expect_too_deep(Kind kind, const std::string& text, int line, int column) {
  const Result r = load(kind, text);
  CHECK(r.code == ROMFACE_ERROR_JSON_SYNTAX);
  CHECK(r.error.code == ROMFACE_ERROR_JSON_SYNTAX);
  CHECK(r.error.line == line);
  CHECK(r.error.column == column);
  CHECK(std::string(r.error.path).empty());
  CHECK(std::string(r.error.message) == std::string(name_of(kind)) + ":" + std::to_string(line) +
                                            ":" + std::to_string(column) + ": " + kJsonTooDeep);
}

}  // namespace

TEST_CASE("json depth: 10^5 and 10^6 open brackets are refused at level 1001, at once",
          "[json][hostile]") {
  for (Kind kind : {Kind::mapping, Kind::profile})
    for (size_t levels : {size_t(100000), size_t(1000000)}) {
      INFO(name_of(kind) << ", " << levels << " levels");
      expect_too_deep(kind, std::string(levels, '['), 1, 1001);  // never closed
      const std::string closed = std::string(levels, '[') + std::string(levels, ']');
      expect_too_deep(kind, closed, 1, 1001);
    }
}

TEST_CASE("json depth: nesting inside a real file is refused with the bracket's line and column",
          "[json][hostile]") {
  const struct {
    Kind kind;
    std::string file;
  } files[] = {{Kind::mapping, read_text(kMapping)}, {Kind::profile, read_text(kProfile)}};
  for (const auto& f : files) {
    INFO(name_of(f.kind));
    // {"extras": {"deep": [[[...: the top object and extras are levels 1 and 2.
    const std::string prefix = "\"extras\": {\"deep\": ";
    expect_too_deep(f.kind, with_first_member(f.file, prefix + std::string(100000, '[')), 1,
                    int(1 + prefix.size() + 998 + 1));
    // Objects, one per line: {"a":\n{"a":\n... level 1001 opens on line 999.
    expect_too_deep(f.kind, with_first_member(f.file, prefix + repeat("{\"a\":\n", 1000000)), 999,
                    1);
  }
}

TEST_CASE("json depth: exactly 1000 levels load, and brackets inside strings do not count",
          "[json][hostile]") {
  const std::string file = read_text(kMapping);
  // Levels 1 (the file) and 2 (extras), then 998 arrays: 1000.
  const std::string deepest =
      "\"extras\": {\"deep\": " + std::string(998, '[') + std::string(998, ']') + "}";
  CHECK(load(Kind::mapping, with_first_member(file, deepest)).code == ROMFACE_OK);
  const std::string one_more =
      "\"extras\": {\"deep\": " + std::string(999, '[') + std::string(999, ']') + "}";
  const Result r = load(Kind::mapping, with_first_member(file, one_more));
  CHECK(r.code == ROMFACE_ERROR_JSON_SYNTAX);
  CHECK(r.error.column == int(2 + std::strlen("\"extras\": {\"deep\": ") + 998));
  // 10^5 brackets (and escaped quotes) inside a string are text, not nesting.
  const std::string note =
      "\"_note\": \"\\\"" + std::string(100000, '[') + std::string(100000, '{') + "\"";
  CHECK(load(Kind::mapping, with_first_member(file, note)).code == ROMFACE_OK);
  CHECK(load(Kind::profile, with_first_member(read_text(kProfile), note)).code == ROMFACE_OK);
}

TEST_CASE("json depth: a syntax error before the deep part is the one reported",
          "[json][hostile]") {
  const Result r = load(Kind::mapping, "{\"format\" 1, \"x\": " + std::string(100000, '['));
  CHECK(r.code == ROMFACE_ERROR_JSON_SYNTAX);
  CHECK(r.error.line == 1);
  CHECK(r.error.column == 11);
  CHECK(std::string(r.error.message).find(kJsonTooDeep) == std::string::npos);
}

TEST_CASE("json depth: duplicate keys and overflowing numbers deep inside keep their exact paths",
          "[json][hostile]") {
  const std::string file = read_text(kMapping);
  const Result dup = load(Kind::mapping,
                          with_first_member(file, "\"extras\": {\"a\": [0, [1, {\"b\": 1, \"b\": 2}]]}"));
  CHECK(dup.code == ROMFACE_ERROR_DUPLICATE_NAME);
  CHECK(std::string(dup.error.path) == "extras.a[1][1].b");
  CHECK(std::string(dup.error.message) ==
        "face.mapping.json: extras.a[1][1].b: key \"b\" appears twice in the same object");
  const Result big =
      load(Kind::mapping, with_first_member(file, "\"extras\": {\"a\": [{}, {\"b\": [1e999]}]}"));
  CHECK(big.code == ROMFACE_ERROR_NOT_FINITE);
  CHECK(std::string(big.error.path) == "extras.a[1].b[0]");
  CHECK(std::string(big.error.message) ==
        "face.mapping.json:1:30: extras.a[1].b[0]: number 1e999 is not finite (it overflows a "
        "double)");
}
