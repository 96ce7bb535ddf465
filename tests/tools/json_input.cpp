// The tools' one JSON reader (editor_tools/pipeline/json_input.h over runtime/shared's
// json_text::parse_json): arrays and objects nested deeper than 1000 levels are refused with the
// file, line and column, 10^5 and 10^6 levels come back at once, errors are located as the
// runtime's are, and it reads what nlohmann reads (a later duplicate key wins, ordered_json keeps
// the first position), in linear time even for objects with 500,000 keys (nlohmann's own
// ordered_json parser searches each object linearly for every key). The commands reading JSON
// (mapping check, mapping limits, bake) refuse deep files through the runtime, with its message.
#include <catch2/catch.hpp>

#include <string>

#include <nlohmann/json.hpp>

#include "errors.h"
#include "json_input.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"

using romface::pipeline::DataError;
using romface_test::run_process;
using romface_test::shell_quote;
using romface_test::kJsonTooDeep;
using romface_test::kSampleData;
using romface_test::kSampleJawTake;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;

namespace {

const romface_test::TempDir kTmp("json_input");

std::string repeat(const std::string& piece, size_t count) {
  std::string out;
  out.reserve(piece.size() * count);
  for (size_t i = 0; i < count; ++i) out += piece;
  return out;
}

// The DataError message of both readers (json and ordered_json) for `text`; they must agree.
std::string refusal(const std::string& text) {
  std::string plain, ordered;
  try {
    romface::pipeline::parse_json_text(text, "in.json");
  } catch (const DataError& e) {
    plain = e.message;
  }
  try {
    romface::pipeline::parse_ordered_json_text(text, "in.json");
  } catch (const DataError& e) {
    ordered = e.message;
  }
  CHECK(ordered == plain);
  return plain;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = kTmp.file(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// `file` (a JSON object) with `member` as its first member.
std::string with_first_member(const std::string& file, const std::string& member) {
  REQUIRE(file.at(0) == '{');
  return "{" + member + "," + file.substr(1);
}

}  // namespace

TEST_CASE("tools json: 10^5 and 10^6 levels are refused at level 1001 with file:line:column",
          "[json][hostile]") {
  for (size_t levels : {size_t(100000), size_t(1000000)}) {
    INFO(levels << " levels");
    CHECK(refusal(std::string(levels, '[')) == std::string("in.json:1:1001: ") + kJsonTooDeep);
    CHECK(refusal(std::string(levels, '[') + std::string(levels, ']')) ==
          std::string("in.json:1:1001: ") + kJsonTooDeep);
    CHECK(refusal(repeat("{\"a\":", levels)) == std::string("in.json:1:5001: ") + kJsonTooDeep);
    CHECK(refusal(repeat("[\n", levels)) == std::string("in.json:1001:1: ") + kJsonTooDeep);
  }
  // Exactly 1000 levels are read; brackets inside strings are text.
  const nlohmann::json deepest =
      romface::pipeline::parse_json_text(std::string(1000, '[') + std::string(1000, ']'), "in");
  CHECK(deepest.is_array());
  const nlohmann::json text = romface::pipeline::parse_json_text(
      "[\"\\\"" + std::string(5000, '[') + "\"]", "in");
  CHECK(text[0].get<std::string>().size() == 5001);
}

TEST_CASE("tools json: syntax errors and overflowing numbers are located as the runtime does",
          "[json][hostile]") {
  CHECK(refusal("{\n  \"a\" 1}") ==
        "in.json:2:7: syntax error while parsing object separator - unexpected number literal; "
        "expected ':'");
  CHECK(refusal("{\"a\": [0, {\"b\": 1e999}]}") ==
        "in.json:1:17: a[1].b: number 1e999 is not finite (it overflows a double)");
  CHECK(refusal("") ==
        "in.json:1:1: syntax error while parsing value - unexpected end of input; expected '[', "
        "'{', or a literal");
  const std::string missing = kTmp.file("missing.json");
  try {
    romface::pipeline::read_json_file(missing);
    FAIL("a missing file was read");
  } catch (const DataError& e) {
    CHECK(e.message == missing + ": cannot read: No such file or directory");
  }
}

TEST_CASE("tools json: reads what nlohmann reads, duplicate keys and key order included",
          "[json]") {
  for (const std::string& path : {kSampleMapping, kSampleProfile}) {
    const std::string text = romface_test::read_text_file(path);
    CHECK(romface::pipeline::parse_ordered_json_text(text, path).dump() ==
          nlohmann::ordered_json::parse(text).dump());
    CHECK(romface::pipeline::parse_json_text(text, path) == nlohmann::json::parse(text));
  }
  const std::string twice = R"({"b": 1, "a": {"x": [1, 2]}, "b": [3], "c": null})";
  CHECK(romface::pipeline::parse_ordered_json_text(twice, "in").dump() ==
        nlohmann::ordered_json::parse(twice).dump());
  CHECK(romface::pipeline::parse_ordered_json_text(twice, "in").dump() ==
        R"({"b":[3],"a":{"x":[1,2]},"c":null})");
  CHECK(romface::pipeline::parse_json_text(twice, "in") == nlohmann::json::parse(twice));
}

TEST_CASE("tools json: an object of 500,000 keys, or one key 500,000 times, reads in linear time",
          "[json][hostile]") {
  std::string many = "{";
  for (size_t k = 0; k < 500000; ++k) many += (k ? ",\"k" : "\"k") + std::to_string(k) + "\":0";
  many += "}";
  const nlohmann::ordered_json keys = romface::pipeline::parse_ordered_json_text(many, "in");
  REQUIRE(keys.size() == 500000);
  CHECK(keys.begin().key() == "k0");
  CHECK((--keys.end()).key() == "k499999");
  const nlohmann::ordered_json once =
      romface::pipeline::parse_ordered_json_text("{" + repeat("\"a\":1,", 500000) + "\"a\":2}", "in");
  REQUIRE(once.size() == 1);
  CHECK(once["a"] == 2);
}

TEST_CASE("tools json: mapping check, mapping limits and bake refuse 10^6 levels at once",
          "[json][hostile]") {
  const std::string member = "\"extras\": " + std::string(1000000, '[');
  const std::string column = std::to_string(1 + member.size() - 1000000 + 999 + 1);
  const std::string mapping =
      write("deep.mapping.json",
            with_first_member(romface_test::read_text_file(kSampleMapping), member));
  const std::string profile =
      write("deep.profile.json",
            with_first_member(romface_test::read_text_file(kSampleProfile), member));
  const std::string out = kTmp.file("never.out");
  const std::string deep_mapping = mapping + ":1:" + column + ": " + kJsonTooDeep;
  const std::string deep_profile = profile + ":1:" + column + ": " + kJsonTooDeep;

  auto r = run_process(romface_test::cli_command() + " mapping check " + shell_quote(mapping) +
                       " --model " + shell_quote(kSampleModel));
  CHECK(r.exit_code == 1);
  CHECK(r.out.find("error: " + deep_mapping + "\n") != std::string::npos);

  r = run_process(romface_test::cli_command() + " mapping limits " + shell_quote(mapping) +
                  " --model " + shell_quote(kSampleModel) + " --clip rom -o " + shell_quote(out));
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface mapping limits: " + deep_mapping + "\n");

  const std::string bake = romface_test::cli_command() + " bake " + shell_quote(kSampleJawTake) +
                           " --model " + shell_quote(kSampleModel) + " -o " + shell_quote(out);
  r = run_process(bake + " --profile " + shell_quote(kSampleProfile) + " --mapping " +
                  shell_quote(mapping));
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface bake: " + deep_mapping + "\n");
  r = run_process(bake + " --profile " + shell_quote(profile) + " --mapping " +
                  shell_quote(kSampleMapping));
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface bake: " + deep_profile + "\n");
  std::ifstream never(out);
  CHECK_FALSE(never.good());
}
