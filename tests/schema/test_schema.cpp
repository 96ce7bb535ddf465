// The JSON Schemas (runtime/schema/romface.{mapping,profile}.schema.json) against the loaders:
// every mapping and profile file of tests/ and samples/, and every case of
// tests/schema/{mapping,profile}.cases.json, is valid by its schema (ajv from the npm package
// ajv-cli, through validate_schema.js) exactly when the loader loads it, except the documents
// that break one of docs/formats.md's loader-only rules, where the two must disagree. Each case
// also pins the loader's code, path and message, and the checker's first problem is the loader's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "romface/romface.h"
#include "run_process.h"
#include "temp_dir.h"
#include "test_check.h"

using Json = nlohmann::ordered_json;
using namespace romface_test;

namespace {

const std::string kSource = ROMFACE_SOURCE_DIR;

// One document to judge: a file of the tests, or a case of a cases file.
struct Document {
  std::string name;  // where it comes from, in messages
  std::string text;
  std::string loader_only;  // the loader-only rule it breaks, or ""
  bool expects = false;     // a case: the loader must say `code` at `path` with `message`
  romface_result code = ROMFACE_OK;
  std::string path, message;
};

Document file_document(const std::string& name, const std::string& text) {
  Document doc;
  doc.name = name;
  doc.text = text;
  return doc;
}

romface_result result_named(const std::string& name) {
#define ROMFACE_X_NAMED_(code, value, text) \
  if (name == #code) return code;
  ROMFACE_RESULT_LIST(ROMFACE_X_NAMED_)
#undef ROMFACE_X_NAMED_
  FAIL("unknown result code " << name);
  return ROMFACE_OK;
}

struct Verdict {
  romface_result code = ROMFACE_OK;
  std::string path, message;  // the checker's first problem (the loader's): path and message
};

// The loader's verdict on `doc` ("mapping" or "profile"); the checker must agree with it.
Verdict load(const std::string& format, const Document& doc) {
  romface_load_desc load_desc{};
  load_desc.source_name = doc.name.c_str();
  romface_check_desc check_desc{};
  check_desc.source_name = doc.name.c_str();
  romface_error error{};
  const char* text = doc.text.data();
  const size_t size = doc.text.size();
  Verdict v;
  std::vector<Problem> problems;
  if (format == "mapping") {
    romface_mapping* mapping = nullptr;
    v.code = romface_mapping_load_memory(text, size, &load_desc, &mapping, &error);
    romface_mapping_destroy(mapping);
    problems = expect_check_agrees(v.code, error, [&](romface_problem_fn fn, void* user) {
      return romface_mapping_check_memory(text, size, &check_desc, fn, user);
    });
  } else {
    romface_profile* profile = nullptr;
    v.code = romface_profile_load_memory(text, size, &load_desc, &profile, &error);
    romface_profile_destroy(profile);
    problems = expect_check_agrees(v.code, error, [&](romface_problem_fn fn, void* user) {
      return romface_profile_check_memory(text, size, &check_desc, fn, user);
    });
  }
  if (!problems.empty()) {
    v.path = problems.front().path;
    v.message = problems.front().message;
  }
  return v;
}

std::string schema_file(const std::string& format) {
  return kSource + "/runtime/schema/romface." + format + ".schema.json";
}

// The schema's verdict on each document (first: valid; second: ajv's line). Writes them into a
// scratch folder and runs validate_schema.js once over it.
std::vector<std::pair<bool, std::string>> schema_verdicts(const std::string& format,
                                                          const std::vector<Document>& docs) {
  std::vector<std::pair<bool, std::string>> verdicts;
#if defined(ROMFACE_NODE)
  INFO("ajv-cli is not installed at " ROMFACE_AJV_CLI_DIR
       ": run `sh cmake/bootstrap.sh test`, or `npm install --prefix <build>/npm ajv-cli@5`");
  REQUIRE(std::filesystem::exists(std::string(ROMFACE_AJV_CLI_DIR) + "/package.json"));
  const TempDir tmp("schema_agreement");
  const std::string folder = tmp.path() + "/" + format;
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (size_t i = 0; i < docs.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%05zu.json", i);
    std::ofstream(folder + name, std::ios::binary) << docs[i].text;
  }
  const ProcessResult r =
      run_process(shell_quote(ROMFACE_NODE) + " " + shell_quote(ROMFACE_VALIDATE_SCHEMA_JS) + " " +
                  shell_quote(ROMFACE_AJV_CLI_DIR) + " " + shell_quote(schema_file(format)) + " " +
                  shell_quote(folder));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  verdicts.resize(docs.size());
  std::istringstream lines(r.out);
  size_t judged = 0;
  for (std::string line; std::getline(lines, line); ++judged) {
    const bool valid = line.rfind("valid ", 0) == 0;
    const size_t index = std::stoul(line.substr(valid ? 6 : 8, 5));  // "[in]valid 00042.json..."
    REQUIRE(index < docs.size());
    verdicts[index] = {valid, line};
  }
  REQUIRE(judged == docs.size());
  std::filesystem::remove_all(folder);
#else
  (void)format;
  (void)docs;
  FAIL(
      "node was not found when CMake configured the tests: install nodejs and npm (`sh "
      "cmake/bootstrap.sh test` does), then configure again");
#endif
  return verdicts;
}

// Every document: valid by the schema exactly when the loader loads it, unless it breaks a
// loader-only rule, where the two must disagree. A case's code, path and message are the loader's.
void expect_agreement(const std::string& format, const std::vector<Document>& docs) {
  const std::vector<std::pair<bool, std::string>> schema = schema_verdicts(format, docs);
  for (size_t i = 0; i < docs.size(); ++i) {
    const Document& doc = docs[i];
    INFO(doc.name);
    const Verdict loader = load(format, doc);
    INFO("loader: " << romface_result_string(loader.code) << " at \"" << loader.path
                    << "\": " << loader.message);
    INFO("schema: " << schema[i].second);
    if (doc.expects) {
      CHECK(loader.code == doc.code);
      CHECK(loader.path == doc.path);
      CHECK(loader.message == doc.message);
    }
    const bool loads = loader.code == ROMFACE_OK;
    if (doc.loader_only.empty()) {
      CHECK(schema[i].first == loads);
    } else {
      INFO("loader-only rule " << doc.loader_only << ": the schema must judge otherwise");
      CHECK(schema[i].first != loads);
    }
  }
}

Json read_json(const std::string& relative) {
  const std::string text = read_text_file(kSource + "/" + relative);
  INFO(relative);
  REQUIRE(!text.empty());
  return Json::parse(text);
}

// tests/schema/FORMAT.cases.json: the base with each case's JSON Patch applied, or its text.
std::vector<Document> cases_of(const std::string& format) {
  const std::string file = "tests/schema/" + format + ".cases.json";
  const Json manifest = read_json(file);
  std::vector<Document> docs;
  for (const Json& c : manifest.at("cases")) {
    Document doc;
    doc.name = file + ": " + c.at("name").get<std::string>();
    doc.text = c.contains("text") ? c["text"].get<std::string>()
                                  : manifest.at("base").patch(c.at("patch")).dump(2);
    doc.expects = true;
    doc.code = result_named(c.at("code").get<std::string>());
    doc.path = c.value("path", "");
    doc.message = c.value("message", "");
    doc.loader_only = c.value("loader_only", "");
    docs.push_back(std::move(doc));
  }
  return docs;
}

// Loader-only documents among the files: tests/schema/files.loader_only.json.
std::map<std::string, std::string> loader_only_files() {
  const Json manifest = read_json("tests/schema/files.loader_only.json");
  std::map<std::string, std::string> rules;
  for (const auto& item : manifest.at("loader_only").items())
    rules[item.key()] = item.value().get<std::string>();
  return rules;
}

// Every *.FORMAT.json under tests/ and samples/, by its path from the source folder, and (for
// the mapping) the documents of tests/data/mapping-cases/constraints_cases.json: its base, and
// the base with each case's "constraints".
std::vector<Document> files_of(const std::string& format) {
  std::vector<std::string> paths;
  for (const char* top : {"tests", "samples"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(kSource + "/" + top)) {
      const std::string path = entry.path().string().substr(kSource.size() + 1);
      const std::string suffix = "." + format + ".json";
      if (entry.is_regular_file() && path.size() > suffix.size() &&
          path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
        paths.push_back(path);
    }
  std::sort(paths.begin(), paths.end());
  std::vector<Document> docs;
  for (const std::string& path : paths)
    docs.push_back(file_document(path, read_text_file(kSource + "/" + path)));
  if (format == "mapping") {
    const std::string file = "tests/data/mapping-cases/constraints_cases.json";
    const Json cases = read_json(file);
    docs.push_back(file_document(file + ": base", cases.at("base").dump(2)));
    for (const Json& c : cases.at("cases")) {
      Json doc = cases.at("base");
      doc["constraints"] = c.at("constraints");
      docs.push_back(file_document(file + ": " + c.at("name").get<std::string>(), doc.dump(2)));
    }
  }
  const std::map<std::string, std::string> rules = loader_only_files();
  for (Document& doc : docs) {
    const auto rule = rules.find(doc.name);
    if (rule != rules.end()) doc.loader_only = rule->second;
  }
  return docs;
}

// docs/formats.md's loader-only rules: the rows "| `rule` | format | ..." of its section
// "## Loader-only rules"; rule -> "mapping", "profile" or "both".
std::map<std::string, std::string> documented_rules() {
  std::istringstream doc(read_text_file(kSource + "/docs/formats.md"));
  std::map<std::string, std::string> rules;
  bool inside = false;
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind("#", 0) == 0) inside = line == "## Loader-only rules";
    if (!inside || line.rfind("| `", 0) != 0) continue;
    const size_t end = line.find('`', 3);
    const size_t cell = line.find('|', end);
    const size_t next = line.find('|', cell + 1);
    REQUIRE(end != std::string::npos);
    REQUIRE(next != std::string::npos);
    std::string format = line.substr(cell + 1, next - cell - 1);
    format.erase(0, format.find_first_not_of(' '));
    format.erase(format.find_last_not_of(' ') + 1);
    rules[line.substr(3, end - 3)] = format;
  }
  return rules;
}

}  // namespace

TEST_CASE("the mapping cases: the loader's code, path and message, and the schema agrees",
          "[schema]") {
  const std::vector<Document> docs = cases_of("mapping");
  REQUIRE(docs.size() >= 100);
  expect_agreement("mapping", docs);
}

TEST_CASE("the profile cases: the loader's code, path and message, and the schema agrees",
          "[schema]") {
  const std::vector<Document> docs = cases_of("profile");
  REQUIRE(docs.size() >= 50);
  expect_agreement("profile", docs);
}

TEST_CASE("every mapping file of tests/ and samples/ is valid by the schema exactly when it loads",
          "[schema]") {
  const std::vector<Document> docs = files_of("mapping");
  REQUIRE(docs.size() >= 30);
  expect_agreement("mapping", docs);
}

TEST_CASE("every profile file of tests/ and samples/ is valid by the schema exactly when it loads",
          "[schema]") {
  const std::vector<Document> docs = files_of("profile");
  REQUIRE(docs.size() >= 2);
  expect_agreement("profile", docs);
}

TEST_CASE("docs/formats.md's loader-only rules are the rules the documents break", "[schema]") {
  const std::map<std::string, std::string> documented = documented_rules();
  REQUIRE(documented.size() >= 10);
  std::map<std::string, std::set<std::string>> broken;  // rule -> formats with a document
  std::set<std::string> names;                          // the files' documents
  for (const char* format : {"mapping", "profile"}) {
    for (const Document& doc : cases_of(format))
      if (!doc.loader_only.empty()) broken[doc.loader_only].insert(format);
    for (const Document& doc : files_of(format)) {
      if (!doc.loader_only.empty()) broken[doc.loader_only].insert(format);
      names.insert(doc.name);
    }
  }
  for (const auto& [rule, formats] : documented) {
    INFO("docs/formats.md rule " << rule << " (" << formats << ")");
    REQUIRE(broken.count(rule));
    const std::set<std::string> expected = formats == "both"
                                               ? std::set<std::string>{"mapping", "profile"}
                                               : std::set<std::string>{formats};
    CHECK(broken[rule] == expected);
  }
  for (const auto& [rule, formats] : broken) {
    INFO("a case breaks the loader-only rule " << rule);
    CHECK(documented.count(rule));
  }
  // Every entry of files.loader_only.json names a document of the files.
  for (const auto& [name, rule] : loader_only_files()) {
    INFO("tests/schema/files.loader_only.json: " << name << ": " << rule);
    CHECK(names.count(name));
  }
}
