// Hostile glTF models, generated here from the bundled MakeHuman head: every glTF reader (the
// viewer's and `mapping check`/`mapping limits`' load_gltf_model, `bake`'s read_gltf) goes
// through load_tinygltf, which checks the GLB container before tinygltf sees it (tinygltf 2.7.0
// forgets the BIN chunk header's 8 bytes and over-reads the heap), the JSON's nesting, and every
// buffer view and accessor after; each refusal names the file and the chunk and byte, or the
// glTF path, and no command writes anything.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "gltf_bake.h"
#include "gltf_model.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"

using nlohmann::json;
using romface_test::run_process;
using romface_test::shell_quote;
using romface_test::kJsonTooDeep;
using romface_test::kSampleData;
using romface_test::kSampleJawTake;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;

namespace {

const romface_test::TempDir kTmp("hostile_gltf");

std::uint32_t le32(const std::string& bytes, size_t at) {
  return std::uint32_t(std::uint8_t(bytes[at])) | std::uint32_t(std::uint8_t(bytes[at + 1])) << 8 |
         std::uint32_t(std::uint8_t(bytes[at + 2])) << 16 |
         std::uint32_t(std::uint8_t(bytes[at + 3])) << 24;
}

void put32(std::string& bytes, size_t at, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[at + size_t(i)] = char((value >> (8 * i)) & 0xff);
}

std::string u32(std::uint32_t value) {
  std::string out(4, '\0');
  put32(out, 0, value);
  return out;
}

constexpr std::uint32_t kJson = 0x4E4F534A, kBin = 0x004E4942;

// The bundled GLB, its JSON and its BIN chunk.
struct Head {
  std::string bytes, json_text, bin;
  json doc;
  size_t bin_chunk = 0;  // byte offset of the BIN chunk's header
  Head() {
    bytes = romface_test::read_text_file(kSampleModel);
    REQUIRE(bytes.size() > 28);
    const size_t json_length = le32(bytes, 12);
    json_text = bytes.substr(20, json_length);
    bin_chunk = 20 + json_length;
    bin = bytes.substr(bin_chunk + 8, le32(bytes, bin_chunk));
    doc = json::parse(json_text);
  }
};

const Head& head() {
  static const Head h;
  return h;
}

// A GLB of chunks (type, data), each padded to 4 bytes (JSON with spaces, others with zeros).
std::string glb(std::initializer_list<std::pair<std::uint32_t, std::string>> chunks) {
  std::string body;
  for (const auto& [type, data] : chunks) {
    std::string padded = data;
    while (padded.size() % 4 != 0) padded += type == kJson ? ' ' : '\0';
    body += u32(std::uint32_t(padded.size())) + u32(type) + padded;
  }
  return "glTF" + u32(2) + u32(std::uint32_t(12 + body.size())) + body;
}

std::string glb_of(const json& doc) { return glb({{kJson, doc.dump()}, {kBin, head().bin}}); }

std::string write(const std::string& name, const std::string& bytes) {
  const std::string path = kTmp.file(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// What load_gltf_model (the viewer, mapping check and limits) and read_gltf (bake) say.
std::string load_error(const std::string& path) {
  romface_gltf::GltfModel model;
  std::string error;
  CHECK_FALSE(romface_gltf::load_gltf_model(path, model, error));
  tinygltf::Model gltf;
  std::string bake_error;
  CHECK_FALSE(romface_gltf::read_gltf(path, gltf, bake_error));
  CHECK(bake_error == error);
  return error;
}

// Every command that reads a model refuses `path` with `message` (after "romface <cmd>: "), exit
// 1, and writes nothing.
void expect_commands_refuse(const std::string& path, const std::string& message) {
  const std::string model = " --model " + shell_quote(path);
  const std::string out = kTmp.file("never.out");
  std::remove(out.c_str());
  const struct {
    const char* name;
    std::string args;
  } commands[] = {
      {"mapping check", shell_quote(kSampleMapping) + model},
      {"mapping limits", shell_quote(kSampleMapping) + model + " --clip rom -o " + shell_quote(out)},
      {"bake", shell_quote(kSampleJawTake) + " --profile " + shell_quote(kSampleProfile) + " --mapping " +
                   shell_quote(kSampleMapping) + model + " -o " + shell_quote(out)},
  };
  for (const auto& c : commands) {
    INFO(c.name);
    const auto r = run_process(romface_test::cli_command() + " " + c.name + " " + c.args);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface " + std::string(c.name) + ": " + message + "\n");
    struct stat status {};
    CHECK(::stat(out.c_str(), &status) != 0);
  }
}

}  // namespace

TEST_CASE("hostile glTF: the bundled head loads, and the GLB rebuilt here loads the same",
          "[gltf][hostile]") {
  romface_gltf::GltfModel original, rebuilt;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, original, error));
  REQUIRE(romface_gltf::load_gltf_model(write("rebuilt.glb", glb_of(head().doc)), rebuilt, error));
  CHECK(rebuilt.joints.size() == original.joints.size());
  CHECK(rebuilt.mesh.positions.size() == original.mesh.positions.size());
}

TEST_CASE("hostile glTF: a BIN chunk 8 bytes longer than the file is refused, not over-read",
          "[gltf][hostile]") {
  std::string bytes = head().bytes;
  const size_t at = head().bin_chunk;
  put32(bytes, at, le32(bytes, at) + 8);
  const std::string path = write("bin_plus_8.glb", bytes);
  const std::string message = path + ": GLB chunk 1 (BIN) at byte " + std::to_string(at) +
                              ": length " + std::to_string(head().bin.size() + 8) +
                              " runs 8 bytes past the end of the file (" +
                              std::to_string(bytes.size()) + " bytes)";
  CHECK(load_error(path) == message);
  expect_commands_refuse(path, message);
}

TEST_CASE("hostile glTF: the GLB header and every chunk are checked, naming chunk and byte",
          "[gltf][hostile]") {
  const std::string json_text = head().doc.dump();
  const std::string good = glb_of(head().doc);
  const size_t json_padded = le32(good, 12), bin_at = 20 + json_padded;
  const size_t unaligned = json_padded + 1;  // never a multiple of 4
  const struct {
    const char* name;
    std::string bytes;
    std::string message;
  } cases[] = {
      {"short.glb", "glTF" + u32(2) + "xy", "GLB header: the file has 10 bytes, the header needs 12"},
      {"version1.glb", "glTF" + u32(1) + good.substr(8),
       "GLB header, byte 4: version 1, only version 2 (glTF 2.0) is read"},
      {"length.glb", good.substr(0, 8) + u32(std::uint32_t(good.size() + 8)) + good.substr(12),
       "GLB header, byte 8: total length " + std::to_string(good.size() + 8) +
           " does not match the file size " + std::to_string(good.size())},
      {"bin_first.glb", glb({{kBin, head().bin}}),
       "GLB chunk 0 (BIN) at byte 12: the first chunk must be JSON (type 0x4E4F534A)"},
      {"empty_json.glb", glb({{kJson, ""}, {kBin, head().bin}}),
       "GLB chunk 0 (JSON) at byte 12: the JSON chunk is empty"},
      {"two_json.glb", glb({{kJson, json_text}, {kJson, json_text}}),
       "GLB chunk 1 (JSON) at byte " + std::to_string(bin_at) + ": a second JSON chunk"},
      {"unknown_second.glb", glb({{kJson, json_text}, {0x12345678, "abcd"}, {kBin, head().bin}}),
       "GLB chunk 1 (type 0x12345678) at byte " + std::to_string(bin_at) +
           ": the second chunk must be BIN (type 0x004E4942)"},
      {"unaligned.glb",
       "glTF" + u32(2) + u32(std::uint32_t(12 + 8 + unaligned)) + u32(std::uint32_t(unaligned)) +
           u32(kJson) + json_text + std::string(unaligned - json_text.size(), ' '),
       "GLB chunk 0 (JSON) at byte 12: length " + std::to_string(unaligned) +
           " is not a multiple of 4 (chunks are 4-byte aligned)"},
      {"trailing.glb",
       good.substr(0, 8) + u32(std::uint32_t(good.size() + 4)) + good.substr(12) +
           std::string(4, '\0'),
       "GLB chunk 2 at byte " + std::to_string(good.size()) +
           ": its 8-byte header does not fit in the 4 bytes left"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    const std::string path = write(c.name, c.bytes);
    CHECK(load_error(path) == path + ": " + c.message);
  }
  // A chunk of an unknown type after BIN is allowed (the specification says to ignore it).
  romface_gltf::GltfModel model;
  std::string error;
  CHECK(romface_gltf::load_gltf_model(
      write("extra_chunk.glb", glb({{kJson, json_text}, {kBin, head().bin}, {0x12345678, "ab"}})),
      model, error));
}

TEST_CASE("hostile glTF: a directory, a device and a missing file are refused by name",
          "[gltf][hostile]") {
  const std::string folder = kTmp.file("a_folder");
  ::mkdir(folder.c_str(), 0755);
  CHECK(load_error(folder) == folder + ": is a directory, not a file");
  expect_commands_refuse(folder, folder + ": is a directory, not a file");
  CHECK(load_error("/dev/null") == "/dev/null: is not a regular file");
  const std::string missing = kTmp.file("missing.glb");
  CHECK(load_error(missing) == missing + ": cannot open: No such file or directory");
  CHECK(load_error(write("empty.glb", "")) == kTmp.file("empty.glb") + ": the file is empty");
  // A .gltf whose buffer is a directory: tinygltf reads it through the same checks.
  json doc = head().doc;
  doc["buffers"][0]["uri"] = "a_folder";  // beside the .gltf
  const std::string gltf = write("buffer_folder.gltf", doc.dump());
  CHECK(load_error(gltf) == gltf + ": File read error : " + folder + " : " + folder +
                                ": is a directory, not a file");
}

TEST_CASE("hostile glTF: 10^7 matrices over a 4 KB view are refused at load, by bake too",
          "[gltf][hostile]") {
  json doc = head().doc;
  const int ibm = doc["skins"][0]["inverseBindMatrices"].get<int>();
  const json& accessor = doc["accessors"][size_t(ibm)];
  const int view = accessor["bufferView"].get<int>();
  const std::uint64_t view_length = doc["bufferViews"][size_t(view)]["byteLength"].get<std::uint64_t>();
  doc["accessors"][size_t(ibm)]["count"] = 10000000;
  const std::string path = write("ibm_10e7.glb", glb_of(doc));
  const std::string message = path + ": accessors[" + std::to_string(ibm) + "]: bufferViews[" +
                              std::to_string(view) +
                              "]: 640000000 bytes needed (10000000 elements of 64 bytes, 64 apart, "
                              "from byte 0), the view has " +
                              std::to_string(view_length);
  CHECK(load_error(path) == message);
  expect_commands_refuse(path, message);
}

TEST_CASE("hostile glTF: JOINTS_n and WEIGHTS_n of a type glTF does not allow are refused for it",
          "[gltf][hostile]") {
  const json& base = head().doc;
  const json& attributes = base["meshes"][0]["primitives"][0]["attributes"];
  const auto accessor_of = [&](const char* attribute) { return attributes[attribute].get<size_t>(); };
  const std::string primitive = "meshes[0] (\"MakeHumanHead\").primitives[0].attributes.";
  const std::string joints_rule = "; glTF allows JOINTS_n only as VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT";
  const std::string weights_rule =
      "; glTF allows WEIGHTS_n only as VEC4 of FLOAT, or of UNSIGNED_BYTE or UNSIGNED_SHORT normalized";
  const struct {
    const char* name;
    const char* attribute;
    json patch;  // merged into the attribute's accessor
    std::string fault;
  } cases[] = {
      // Float joints over the view written for UNSIGNED_SHORT: refused for the type, not for the
      // 64608 bytes the view then lacks.
      {"joints_float.glb", "JOINTS_0", {{"componentType", 5126}}, "VEC4 of FLOAT" + joints_rule},
      {"joints_vec3.glb", "JOINTS_1", {{"type", "VEC3"}}, "VEC3 of UNSIGNED_SHORT" + joints_rule},
      {"joints_uint.glb", "JOINTS_0", {{"componentType", 5125}}, "VEC4 of UNSIGNED_INT" + joints_rule},
      {"weights_short.glb", "WEIGHTS_0", {{"componentType", 5123}},
       "VEC4 of UNSIGNED_SHORT, not normalized" + weights_rule},
      {"weights_byte.glb", "WEIGHTS_1", {{"componentType", 5120}, {"normalized", true}},
       "VEC4 of BYTE" + weights_rule},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    json doc = base;
    const size_t accessor = accessor_of(c.attribute);
    doc["accessors"][accessor].update(c.patch);
    const std::string path = write(c.name, glb_of(doc));
    const std::string message = path + ": " + primitive + c.attribute + ": accessors[" +
                                std::to_string(accessor) + "] is " + c.fault;
    CHECK(load_error(path) == message);
    if (std::string(c.name) == "joints_float.glb") expect_commands_refuse(path, message);
  }
  json doc = base;
  doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_1"] = 99;
  const std::string path = write("weights_missing.glb", glb_of(doc));
  CHECK_THAT(load_error(path), Catch::Contains("WEIGHTS_1") && Catch::Contains("99"));
}

TEST_CASE("hostile glTF: accessors no reader uses are checked too (bake copies them)",
          "[gltf][hostile]") {
  const json base = head().doc;
  const size_t next = base["accessors"].size();
  const std::uint64_t view0 = base["bufferViews"][0]["byteLength"].get<std::uint64_t>();
  const std::string bin_bytes = std::to_string(head().bin.size());
  const std::string accessor = "accessors[" + std::to_string(next) + "]";
  const std::string where = accessor + ": ";
  const struct {
    const char* name;
    json accessor;
    std::string message;
  } cases[] = {
      {"unused_10e7.glb",
       {{"bufferView", 0}, {"componentType", 5126}, {"count", 10000000}, {"type", "MAT4"}},
       where + "bufferViews[0]: 640000000 bytes needed (10000000 elements of 64 bytes, 64 apart, "
               "from byte 0), the view has " + std::to_string(view0)},
      {"overflow.glb",
       {{"bufferView", 0}, {"componentType", 5126}, {"count", std::uint64_t(1) << 62}, {"type", "MAT4"}},
       where + "bufferViews[0]: more than 18446744073709551615 bytes needed (4611686018427387904 "
               "elements of 64 bytes, 64 apart, from byte 0), the view has " + std::to_string(view0)},
      {"zeros.glb", {{"componentType", 5126}, {"count", (1 << 24) + 1}, {"type", "SCALAR"}},
       where + "16777217 SCALAR elements without a bufferView (zeros) hold more than the 16777216 "
               "numbers allowed"},
      {"sparse.glb",
       {{"componentType", 5126}, {"count", 4}, {"type", "SCALAR"},
        {"sparse", {{"count", 2}, {"indices", {{"bufferView", 0}, {"byteOffset", view0 - 4}, {"componentType", 5125}}},
                    {"values", {{"bufferView", 0}}}}}},
       accessor + ".sparse: bufferViews[0]: " + std::to_string(view0 + 4) + " bytes needed (2 elements "
               "of 4 bytes, 4 apart, from byte " + std::to_string(view0 - 4) + "), the view has " +
               std::to_string(view0)},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    json doc = base;
    doc["accessors"].push_back(c.accessor);
    const std::string path = write(c.name, glb_of(doc));
    CHECK(load_error(path) == path + ": " + c.message);
  }
  // A buffer view past its buffer, and one an image would be decoded from (by tinygltf, while it
  // loads: checked before).
  json doc = base;
  doc["bufferViews"][0]["byteLength"] = head().bin.size() + 4;
  std::string path = write("view.glb", glb_of(doc));
  const std::uint64_t offset0 = base["bufferViews"][0].value("byteOffset", std::uint64_t(0));
  CHECK(load_error(path) == path + ": bufferViews[0]: bytes " + std::to_string(offset0) + " to " +
                                std::to_string(offset0 + head().bin.size() + 4) +
                                " lie outside buffers[0] (" + bin_bytes + " bytes)");
  doc = base;
  const size_t image_view = doc["bufferViews"].size();
  doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", head().bin.size() - 4}, {"byteLength", 8}});
  doc["images"] = {{{"bufferView", image_view}, {"mimeType", "image/png"}}};
  path = write("image.glb", glb_of(doc));
  CHECK(load_error(path) == path + ": images[0]: bufferViews[" + std::to_string(image_view) +
                                "]: bytes " + std::to_string(head().bin.size() - 4) + " to " +
                                std::to_string(head().bin.size() + 4) + " lie outside buffers[0] (" +
                                bin_bytes + " bytes)");
  // A buffer longer than the BIN chunk: tinygltf's own check, with the file's name.
  doc = base;
  doc["buffers"][0]["byteLength"] = head().bin.size() + 4;
  path = write("buffer.glb", glb_of(doc));
  CHECK(load_error(path) == path + ": Invalid `byteLength'. Must be equal or less than binary size: "
                                "`byteLength' = " + std::to_string(head().bin.size() + 4) +
                                ", binary size = " + bin_bytes);
}

TEST_CASE("hostile glTF: JSON nested 10^5 and 10^6 levels is refused before tinygltf parses it",
          "[gltf][hostile]") {
  const std::string text = head().doc.dump();
  REQUIRE(text.back() == '}');
  const std::string prefix = text.substr(0, text.size() - 1) + ",\"extras\":";
  for (size_t levels : {size_t(100000), size_t(1000000)}) {
    INFO(levels << " levels");
    // The document is level 1, extras' arrays levels 2...: level 1001 is the 1000th bracket.
    const std::string deep = prefix + std::string(levels, '[') + std::string(levels, ']') + "}";
    const std::string column = std::to_string(prefix.size() + 1000);
    const std::string binary = write("deep.glb", glb({{kJson, deep}, {kBin, head().bin}}));
    CHECK(load_error(binary) == binary + ": GLB chunk 0 (JSON) at byte 12, line 1, column " +
                                    column + ": " + kJsonTooDeep);
    const std::string gltf = write("deep.gltf", deep);
    CHECK(load_error(gltf) == gltf + ": line 1, column " + column + ": " + kJsonTooDeep);
    if (levels == 1000000)
      expect_commands_refuse(binary, binary + ": GLB chunk 0 (JSON) at byte 12, line 1, column " +
                                         column + ": " + kJsonTooDeep);
  }
  // Syntax errors in the JSON chunk are located too.
  const std::string broken = write("broken.glb", glb({{kJson, "{\"asset\": {\"version\" \"2.0\"}}"}}));
  CHECK(load_error(broken) == broken + ": GLB chunk 0 (JSON) at byte 12, line 1, column 22: "
                                       "syntax error while parsing object separator - unexpected "
                                       "string literal; expected ':'");
}

TEST_CASE("hostile glTF: a scene, node or sampler with nothing in it is written back as {}",
          "[gltf][hostile]") {
  // Found by fuzz_gltf (tests/data/fuzz-regressions/gltf_scene_without_nodes.gltf): tinygltf
  // 2.7 writes such an object as null, which readers (its own) refuse, so bake wrote a GLB it
  // could not read back.
  tinygltf::Model model;
  std::string error;
  REQUIRE(romface_gltf::read_gltf(kSampleModel, model, error));
  model.scenes.emplace_back();    // a scene without nodes
  model.nodes.emplace_back();     // a node with nothing
  model.samplers.emplace_back();  // a sampler with the defaults
  const std::string path = write("empty_objects.glb", romface_gltf::glb_bytes(model));
  tinygltf::Model again;
  INFO(error);
  REQUIRE(romface_gltf::read_gltf(path, again, error));
  CHECK(again.scenes.size() == model.scenes.size());
  CHECK(again.nodes.size() == model.nodes.size());
  CHECK(again.samplers.size() == model.samplers.size());
  romface_gltf::GltfModel loaded;
  CHECK(romface_gltf::load_gltf_model(path, loaded, error));
  // The fuzzer's input itself: read, baked, read back.
  const std::string found = std::string(ROMFACE_TEST_DATA_DIR) +
                            "/fuzz-regressions/gltf_scene_without_nodes.gltf";
  tinygltf::Model fuzzed;
  REQUIRE(romface_gltf::read_gltf(found, fuzzed, error));
  tinygltf::Model baked_back;
  REQUIRE(romface_gltf::read_gltf(write("fuzzed.glb", romface_gltf::glb_bytes(fuzzed)),
                                  baked_back, error));
  REQUIRE(baked_back.scenes.size() == 1);
  CHECK(baked_back.scenes[0].nodes.empty());
}
