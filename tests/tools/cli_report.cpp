// `romface report`: a well-formed, self-contained SVG naming every marker (escaped), with
// trajectory paths when a take is given; exit codes for usage and data errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_process.h"
#include "sample_data.h"
#include "trc.h"

using nlohmann::json;
using romface_test::kSampleJawTrc;

namespace {

const std::string kTmp = std::string(ROMFACE_TEST_TMP_DIR) + "/cli_report." + std::to_string(getpid());  // per process: cases run in parallel

using romface_test::shell_quote;

void write_text(const std::string& path, const std::string& text) {
  std::system(("mkdir -p " + shell_quote(kTmp)).c_str());
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

// A profile of the jaw take without cleaning: rest = frame 0, min/max over the take.
const romface::tools::Take& jaw_take() {
  static const romface::tools::Take take = [] {
    romface::tools::Take t;
    romface::tools::TakeError error;
    const bool ok = romface::tools::load_trc(kSampleJawTrc, t, error);
    INFO(error.to_string());
    REQUIRE(ok);
    return t;
  }();
  return take;
}

// With `stabilised`, the forehead and nose-top markers are the profile's stable markers.
std::string jaw_profile(bool stabilised = false) {
  const romface::tools::Take& take = jaw_take();
  json markers = json::array();
  for (size_t m = 0; m < take.marker_count(); ++m) {
    std::vector<float> rest(3), lo(3), hi(3);
    for (int a = 0; a < 3; ++a) rest[a] = lo[a] = hi[a] = float(take.position(0, m)[a]);
    for (size_t f = 0; f < take.frame_count(); ++f)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], float(take.position(f, m)[a]));
        hi[a] = std::max(hi[a], float(take.position(f, m)[a]));
      }
    markers.push_back({{"name", take.marker_names[m]}, {"rest", rest}, {"min", lo}, {"max", hi}});
  }
  json profile = {{"format", "romface.profile"}, {"version", 1}, {"units", "mm"},
                  {"rate_hz", 60}, {"markers", markers}};
  if (stabilised) profile["stabilisation"] = {{"markers", {"ForeHead_M", "ForeHead_L", "NoseTop"}}};
  const std::string path = kTmp + (stabilised ? "/jaw_stable.profile.json" : "/jaw.profile.json");
  write_text(path, profile.dump(1));
  return path;
}

// Checks that every tag is closed in order (an XML-ish well-formedness check) and that no
// script or external reference is present; returns the number of elements.
size_t check_balanced(const std::string& svg) {
  std::vector<std::string> open;
  size_t elements = 0;
  size_t at = 0;
  while ((at = svg.find('<', at)) != std::string::npos) {
    const size_t end = svg.find('>', at);
    REQUIRE(end != std::string::npos);
    const std::string tag = svg.substr(at + 1, end - at - 1);
    at = end + 1;
    if (tag.empty()) FAIL("empty tag");
    if (tag[0] == '?' || tag[0] == '!') continue;  // declaration, comment
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      INFO("closing </" << name << ">");
      REQUIRE_FALSE(open.empty());
      REQUIRE(open.back() == name);
      open.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    ++elements;
    if (tag.back() != '/') open.push_back(name);
  }
  INFO("unclosed: " << (open.empty() ? "" : open.back()));
  CHECK(open.empty());
  CHECK(svg.find("<script") == std::string::npos);
  CHECK(svg.find("href") == std::string::npos);
  // Text outside tags holds no raw '&' except entities.
  for (size_t amp = svg.find('&'); amp != std::string::npos; amp = svg.find('&', amp + 1)) {
    const std::string rest = svg.substr(amp, 7);
    const bool entity = rest.rfind("&amp;", 0) == 0 || rest.rfind("&lt;", 0) == 0 ||
                        rest.rfind("&gt;", 0) == 0 || rest.rfind("&quot;", 0) == 0 ||
                        rest.rfind("&apos;", 0) == 0;
    INFO(rest);
    CHECK(entity);
  }
  return elements;
}

}  // namespace

TEST_CASE("report: a profile alone draws every marker's ranges", "[report]") {
  const std::string profile = jaw_profile(true);
  const std::string out = kTmp + "/profile.svg";
  std::remove(out.c_str());
  const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                           shell_quote(profile) + " -o " + shell_quote(out));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string svg = romface_test::read_text_file(out);
  REQUIRE(svg.rfind("<?xml", 0) == 0);
  CHECK(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\"") != std::string::npos);
  CHECK(check_balanced(svg) > 100);
  for (const std::string& name : jaw_take().marker_names) {
    INFO(name);
    CHECK(svg.find(">" + name) != std::string::npos);
  }
  CHECK(svg.find("Jaw &amp; chin") != std::string::npos);  // grouped by region
  CHECK(svg.find("(mm)") != std::string::npos);            // units
  CHECK(svg.find("ForeHead_M <tspan class=\"tag\">stable</tspan>") != std::string::npos);
  CHECK(svg.find("class=\"trajectory") == std::string::npos);
}

TEST_CASE("report: with a take, trajectories over time against the profile's range", "[report]") {
  const std::string profile = jaw_profile();
  const std::string out = kTmp + "/take.svg";
  const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                           shell_quote(profile) + " " + shell_quote(kSampleJawTrc) +
                                           " -o " + shell_quote(out));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string svg = romface_test::read_text_file(out);
  check_balanced(svg);
  size_t paths = 0;
  for (size_t at = svg.find("<path class=\"trajectory"); at != std::string::npos;
       at = svg.find("<path class=\"trajectory", at + 1))
    ++paths;
  CHECK(paths == 3 * jaw_take().marker_count());
  CHECK(svg.find("Trajectories: AnimFace_JawMoCap.trc") != std::string::npos);
  // The take is the profile's own and nothing is cleaned, so nothing lies outside the range.
  CHECK(svg.find("class=\"warn\"") == std::string::npos);
}

TEST_CASE("report: names are escaped", "[report]") {
  const std::string profile = kTmp + "/odd.profile.json";
  const json doc = {{"format", "romface.profile"}, {"version", 1}, {"units", "m"},
                    {"markers",
                     {{{"name", "Lip<&>\"'1"}, {"rest", {0, 0, 0}}, {"min", {-0.01, 0, 0}}, {"max", {0.02, 0, 0}}},
                      {{"name", "]]>x"}, {"rest", {1, 1, 1}}, {"min", {1, 1, 1}}, {"max", {1, 1, 1}}}}}};
  write_text(profile, doc.dump());
  const std::string out = kTmp + "/odd.svg";
  const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                           shell_quote(profile) + " -o " + shell_quote(out));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string svg = romface_test::read_text_file(out);
  check_balanced(svg);
  CHECK(svg.find("Lip&lt;&amp;&gt;&quot;&apos;1") != std::string::npos);
  CHECK(svg.find("]]&gt;x") != std::string::npos);
  CHECK(svg.find("Lip<") == std::string::npos);
}

TEST_CASE("report: usage and data errors", "[report]") {
  SECTION("--help") {
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report --help");
    CHECK(r.exit_code == 0);
  }
  SECTION("no output is a usage error") {
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                             shell_quote(jaw_profile()));
    CHECK(r.exit_code == 2);
  }
  SECTION("a missing profile names the file") {
    const std::string missing = kTmp + "/missing.profile.json";
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                             shell_quote(missing) + " -o " + shell_quote(kTmp + "/x.svg"));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(missing) != std::string::npos);
  }
  SECTION("a missing take names the file") {
    const std::string missing = kTmp + "/missing.trc";
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                             shell_quote(jaw_profile()) + " " + shell_quote(missing) +
                                             " -o " + shell_quote(kTmp + "/x.svg"));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(missing) != std::string::npos);
  }
  SECTION("the output may not overwrite the profile") {
    const std::string profile = jaw_profile();
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " report " +
                                             shell_quote(profile) + " -o " + shell_quote(profile));
    CHECK(r.exit_code == 2);
  }
}
