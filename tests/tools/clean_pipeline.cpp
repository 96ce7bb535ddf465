// The cleaning pipeline and the profile builder (clean.h) on synthetic takes with known motion:
// gap counts, stabilisation onto the reference, jaw removal (rigid and thesis), profile ranges,
// the runtime loading what the tools write, and the cleaning block's round trip.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <atomic>
#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "butterworth.h"
#include "clean.h"
#include "event_filter.h"
#include "parallel.h"
#include "romface/romface.h"
#include "synthetic_face.h"

using romface::tools::CleanReport;
using romface::tools::CleanSettings;
using romface::tools::FilterType;
using romface::tools::JawMethod;
using romface::tools::RangeChoice;
using romface::tools::RestChoice;
using romface::tools::Take;
using romface_test::SyntheticFace;
using romface_test::Vec3;

namespace {

const std::vector<std::string> kStable{"FaceRobot_LEar",      "FaceRobot_REar",
                                       "FaceRobot_RBHD",      "FaceRobot_LBHD",
                                       "FaceRobot_LForehead", "FaceRobot_RForehead",
                                       "FaceRobot_NoseBridge", "FaceRobot_NoseTip"};
const std::vector<std::string> kJaw{"FaceRobot_Chin", "FaceRobot_LJawEnd", "FaceRobot_RJawEnd"};
const std::vector<std::string> kLowerLip{"FaceRobot_LipLower", "FaceRobot_LLipLowerBend",
                                         "FaceRobot_RLipLowerBend"};

Vec3 at(const Take& take, std::size_t f, std::size_t m) {
  const double* p = take.position(f, m);
  return {p[0], p[1], p[2]};
}

bool is_in(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

void clean(Take& take, const CleanSettings& settings, CleanReport& report) {
  std::string error;
  const bool ok = romface::tools::clean_take(take, settings, nullptr, report, error);
  INFO(error);
  REQUIRE(ok);
}

// RMS distance of the lower-lip markers from the truth with the jaw removed.
double lower_lip_error(const SyntheticFace& face, const Take& take) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < take.frame_count(); ++f)
    for (const std::string& name : kLowerLip) {
      const std::size_t m = *take.find_marker(name);
      const double d = romface_test::distance(at(take, f, m), face.jaw_removed(f, m));
      sum += d * d;
      ++n;
    }
  return std::sqrt(sum / double(n));
}

// The Take-level low-pass of `type`, axis by axis: lowpass_take, or event_filter_with_gaps.
bool lowpass_take_as(Take& take, FilterType type, int order, double cutoff_hz,
                     romface::tools::FilterStats& stats, std::string& error) {
  if (type == FilterType::butterworth)
    return romface::tools::lowpass_take(take, order, cutoff_hz, &stats, &error);
  romface::tools::EventFilter filter;
  if (!romface::tools::design_event_filter(order, cutoff_hz, take.data_rate_hz, filter, &error))
    return false;
  romface::tools::EventScratch scratch;
  const std::size_t columns = take.marker_count() * 3;
  for (std::size_t c = 0; c < columns; ++c) {
    const romface::tools::FilterStats s = romface::tools::event_filter_with_gaps(
        filter, take.positions.data() + c, take.frame_count(), columns, scratch);
    stats.runs_filtered += s.runs_filtered;
    stats.runs_short_padding += s.runs_short_padding;
    stats.samples_filtered += s.samples_filtered;
  }
  return true;
}

// A take whose values are known exactly: marker A x = f, y = 100 - f, z = 5 over 101 frames;
// marker B has a spike at frame 60.
Take ramp_take() {
  Take take;
  take.marker_names = {"A", "B"};
  take.resize(101, 2);
  take.data_rate_hz = take.camera_rate_hz = 100.0;
  for (std::size_t f = 0; f < 101; ++f) {
    take.frame_numbers[f] = long(f) + 1;
    take.times[f] = double(f) / 100.0;
    double* a = take.position(f, 0);
    a[0] = double(f);
    a[1] = 100.0 - double(f);
    a[2] = 5.0;
    double* b = take.position(f, 1);
    b[0] = f == 60 ? 1000.0 : std::sin(double(f));
    b[1] = 1.0;
    b[2] = -double(f % 7);
  }
  return take;
}

nlohmann::ordered_json profile_of(const std::vector<const Take*>& takes, const CleanSettings& settings,
                                  const RangeChoice& range, std::vector<std::string>* warnings = nullptr) {
  std::vector<std::string> files;
  for (std::size_t i = 0; i < takes.size(); ++i) files.push_back("take" + std::to_string(i) + ".trc");
  nlohmann::ordered_json profile;
  std::string error;
  const bool ok = romface::tools::build_profile(takes, files, settings, nlohmann::json::object(),
                                                range, profile, error, warnings);
  INFO(error);
  REQUIRE(ok);
  return profile;
}

std::vector<double> vec(const nlohmann::ordered_json& j) { return j.get<std::vector<double>>(); }

romface_profile* load_runtime(const std::string& text) {
  romface_profile* profile = nullptr;
  romface_error error{};
  const romface_result result =
      romface_profile_load_memory(text.data(), text.size(), nullptr, &profile, &error);
  INFO(error.message);
  REQUIRE(result == ROMFACE_OK);
  return profile;
}

}  // namespace

TEST_CASE("gap fill: known gaps are filled or left, and counted per marker axis") {
  SyntheticFace face = romface_test::make_synthetic_face();
  Take& take = face.take;
  romface_test::blank(take, face.index("LEyebrowMid"), 100, 5);   // filled
  romface_test::blank(take, face.index("LPuffer"), 200, 30);      // longer than max_gap
  romface_test::blank(take, face.index("RPuffer"), 0, 3);         // touches the start
  CleanSettings settings;
  settings.max_gap = 10;
  CleanReport report;
  clean(take, settings, report);
  CHECK(report.gaps_filled == 3);
  CHECK(report.samples_filled == 15);
  CHECK(report.gaps_left == 6);
  CHECK(report.samples_left == 3 * (30 + 3));
  for (std::size_t f = 100; f < 105; ++f) {
    const std::size_t m = face.index("LEyebrowMid");
    const Vec3 world = romface_test::add(face.head_rotation[f] * face.head_local[f * face.markers + m],
                                         face.head_translation[f]);
    CHECK(romface_test::distance(at(take, f, m), world) < 0.05);
  }
  CHECK_FALSE(take.present(210, face.index("LPuffer")));
  CHECK_FALSE(take.present(0, face.index("RPuffer")));
}

TEST_CASE("stabilisation: stable markers sit on their reference, face motion relative to the head is kept") {
  SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, face.index("LBHD"), 300, 20);  // 7 stable markers are enough
  CleanSettings settings;
  settings.stable = kStable;
  const std::size_t rest = GENERATE(std::size_t{0}, std::size_t{250});
  settings.rest = RestChoice{rest, rest};
  CleanReport report;
  clean(face.take, settings, report);
  CHECK(report.frames_stabilised == face.take.frame_count());
  CHECK(report.frames_unstabilised == 0);
  CHECK(romface::tools::median_of(report.stabilise_rms) < 1e-3);
  double worst_stable = 0, worst_face = 0;
  for (std::size_t f = 0; f < face.take.frame_count(); ++f)
    for (std::size_t m = 0; m < face.markers; ++m) {
      if (!face.take.present(f, m)) continue;
      const double d = romface_test::distance(at(face.take, f, m), face.stabilised(f, m, rest));
      double& worst = is_in(kStable, face.take.marker_names[m]) ? worst_stable : worst_face;
      worst = std::max(worst, d);
    }
  INFO("rest frame " << rest);
  CHECK(worst_stable < 1e-3);
  CHECK(worst_face < 1e-3);
}

TEST_CASE("stabilisation: a rest range averages the reference over its frames") {
  SyntheticFace face = romface_test::make_synthetic_face();
  CleanSettings settings;
  settings.stable = kStable;
  settings.rest = RestChoice{10, 19};
  nlohmann::json preparation;
  std::string error;
  REQUIRE(romface::tools::preparation_profile(face.take, settings, preparation, error));
  const nlohmann::json& reference = preparation["stabilisation"]["reference"];
  REQUIRE(reference.size() == kStable.size());
  for (std::size_t i = 0; i < kStable.size(); ++i) {
    const std::size_t m = *face.take.find_marker(kStable[i]);
    for (std::size_t k = 0; k < 3; ++k) {
      double mean = 0;
      for (std::size_t f = 10; f <= 19; ++f) mean += face.take.position(f, m)[k] / 10.0;
      CHECK(reference[i][k].get<double>() == Approx(mean).margin(1e-9));
    }
  }
}

TEST_CASE("stabilisation: frames with fewer than 3 stable markers are counted and reported") {
  SyntheticFace face = romface_test::make_synthetic_face();
  for (std::size_t i = 0; i < 6; ++i) romface_test::blank(face.take, *face.take.find_marker(kStable[i]), 50, 10);
  CleanSettings settings;
  settings.stable = kStable;
  CleanReport report;
  clean(face.take, settings, report);
  CHECK(report.frames_unstabilised == 10);
  CHECK(report.frames_stabilised == face.take.frame_count() - 10);
  REQUIRE(report.unstabilised_frames.size() == 10);
  CHECK(report.unstabilised_frames.front() == 50);
  CHECK(report.unstabilised_frames.back() == 59);
}

TEST_CASE("jaw removal (rigid) removes the jaw's rotation from the lower lip and keeps lip-only motion") {
  SyntheticFace face = romface_test::make_synthetic_face();
  const SyntheticFace untouched = face;
  CleanSettings settings;
  settings.stable = kStable;
  settings.jaw = kJaw;
  settings.lower_lip = kLowerLip;
  settings.jaw_method = JawMethod::rigid;
  CleanReport report;
  clean(face.take, settings, report);
  CHECK(report.frames_jaw_failed == 0);
  CHECK(lower_lip_error(face, face.take) < 1e-3);
  // The lip-only motion (about 2.3 mm) is still there; the jaw's (up to ~15 mm) is gone.
  const std::size_t lip = face.index("LipLower");
  double lip_travel = 0, jaw_travel = 0;
  for (std::size_t f = 0; f < face.take.frame_count(); ++f) {
    lip_travel = std::max(lip_travel, romface_test::distance(at(face.take, f, lip), at(face.take, 0, lip)));
    jaw_travel = std::max(jaw_travel, romface_test::distance(untouched.stabilised(f, lip), untouched.stabilised(0, lip)));
  }
  CHECK(lip_travel > 2.0);
  CHECK(lip_travel < 2.5);
  CHECK(jaw_travel > 10.0);
  // The jaw markers themselves keep the jaw's motion.
  const std::size_t chin = face.index("Chin");
  for (std::size_t f = 0; f < face.take.frame_count(); f += 37)
    CHECK(romface_test::distance(at(face.take, f, chin), face.stabilised(f, chin)) < 1e-3);
}

TEST_CASE("jaw removal (thesis) turns the lower lip back about the hinge, as rigid does") {
  double errors[2] = {0, 0};
  for (const JawMethod method : {JawMethod::rigid, JawMethod::thesis}) {
    SyntheticFace face = romface_test::make_synthetic_face();
    CleanSettings settings;
    settings.stable = kStable;
    settings.jaw = kJaw;
    settings.lower_lip = kLowerLip;
    settings.jaw_method = method;
    CleanReport report;
    clean(face.take, settings, report);
    CHECK(report.frames_jaw_failed == 0);
    for (std::size_t f = 0; f < face.take.frame_count(); ++f)
      for (const std::string& name : kLowerLip) CHECK(face.take.present(f, *face.take.find_marker(name)));
    errors[method == JawMethod::thesis] = lower_lip_error(face, face.take);
  }
  SyntheticFace reference = romface_test::make_synthetic_face();
  CleanSettings stabilise_only;
  stabilise_only.stable = kStable;
  CleanReport report;
  clean(reference.take, stabilise_only, report);
  const double no_removal = lower_lip_error(reference, reference.take);
  std::printf("jaw removal, lower-lip RMS error vs truth: rigid %.5f, thesis %.5f, none %.3f mm\n",
              errors[0], errors[1], no_removal);
  // The actor's jaw turns about the line through its jaw ends: both methods undo it (the
  // thesis' own chin subtraction left about half the turn in the lip).
  CHECK(no_removal > 2.0);
  CHECK(errors[0] < 1e-3);
  CHECK(errors[1] < 1e-3);
}

TEST_CASE("jaw removal: frames where the jaw fit fails leave the children missing and are counted") {
  SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, face.index("Chin"), 40, 5);
  romface_test::blank(face.take, face.index("LJawEnd"), 40, 5);
  CleanSettings settings;
  settings.jaw = kJaw;
  settings.lower_lip = kLowerLip;
  CleanReport report;
  clean(face.take, settings, report);
  CHECK(report.frames_jaw_failed == 5);
  CHECK_FALSE(face.take.present(42, face.index("LipLower")));
  CHECK(face.take.present(45, face.index("LipLower")));
}

TEST_CASE("several takes are stabilised to the first take's reference") {
  SyntheticFace first = romface_test::make_synthetic_face();
  romface_test::SyntheticFaceOptions other_options;
  other_options.frames = 300;
  SyntheticFace second = romface_test::make_synthetic_face(other_options);
  // The second take starts elsewhere: the actor turned and stepped between takes.
  const romface_test::Mat3 turn = romface_test::axis_angle({0, 1, 0}, 0.8);
  for (std::size_t f = 0; f < second.take.frame_count(); ++f)
    for (std::size_t m = 0; m < second.markers; ++m) {
      double* p = second.take.position(f, m);
      const Vec3 moved = romface_test::add(turn * Vec3{p[0], p[1], p[2]}, {300, 0, -150});
      for (std::size_t k = 0; k < 3; ++k) p[k] = moved[k];
    }
  CleanSettings settings;
  settings.stable = kStable;
  settings.rest = RestChoice{5, 5};
  std::string error;
  nlohmann::json preparation;
  REQUIRE(romface::tools::preparation_profile(first.take, settings, preparation, error));
  CleanReport report;
  REQUIRE(romface::tools::prepare_take(first.take, preparation, report, error));
  REQUIRE(romface::tools::prepare_take(second.take, preparation, report, error));
  double worst = 0;
  for (std::size_t f = 0; f < second.take.frame_count(); ++f)
    for (std::size_t m = 0; m < second.markers; ++m)
      worst = std::max(worst, romface_test::distance(at(second.take, f, m), first.stabilised(f, m, 5)));
  CHECK(worst < 1e-3);
}

TEST_CASE("profile: rest from a frame or a range, min/max absolute or percentile (widened to the rest)") {
  const Take take = ramp_take();
  CleanSettings settings;
  SECTION("minmax, rest frame 0") {
    const auto p = profile_of({&take}, settings, RangeChoice{});
    const auto& a = p["markers"][0];
    CHECK(a["name"] == "A");
    CHECK(vec(a["rest"]) == std::vector<double>{0, 100, 5});
    CHECK(vec(a["min"]) == std::vector<double>{0, 0, 5});
    CHECK(vec(a["max"]) == std::vector<double>{100, 100, 5});
    CHECK(p["markers"][1]["max"][0].get<double>() == 1000.0);  // the spike
  }
  SECTION("rest frame 50") {
    settings.rest = RestChoice{50, 50};
    const auto p = profile_of({&take}, settings, RangeChoice{});
    CHECK(vec(p["markers"][0]["rest"]) == std::vector<double>{50, 50, 5});
  }
  SECTION("rest range 10:20 is the mean") {
    settings.rest = RestChoice{10, 20};
    const auto p = profile_of({&take}, settings, RangeChoice{});
    CHECK(vec(p["markers"][0]["rest"]) == std::vector<double>{15, 85, 5});
    CHECK(p["provenance"]["rest"]["first_frame"] == 10);
    CHECK(p["provenance"]["rest"]["last_frame"] == 20);
  }
  SECTION("percentile 2.5 (numpy's linear interpolation), widened to contain the rest") {
    settings.rest = RestChoice{0, 0};
    const auto p = profile_of({&take}, settings, RangeChoice{true, 2.5});
    const auto& a = p["markers"][0];
    CHECK(a["min"][0].get<double>() == 0.0);             // 2.5, widened to the rest x = 0
    CHECK(a["max"][0].get<double>() == Approx(97.5));
    CHECK(a["min"][1].get<double>() == Approx(2.5));
    CHECK(a["max"][1].get<double>() == 100.0);           // 97.5, widened to the rest y = 100
    CHECK(p["markers"][1]["max"][0].get<double>() < 1.0);  // the spike is gone
    CHECK(p["provenance"]["range"]["method"] == "percentile");
    CHECK(p["provenance"]["range"]["low"].get<double>() == 2.5);
    CHECK(p["provenance"]["range"]["high"].get<double>() == 97.5);
  }
  SECTION("percentile in the middle of two order statistics") {
    settings.rest = RestChoice{50, 50};
    const auto p = profile_of({&take}, settings, RangeChoice{true, 0.25});
    CHECK(p["markers"][0]["min"][0].get<double>() == Approx(0.25));
    CHECK(p["markers"][0]["max"][0].get<double>() == Approx(99.75));
  }
  SECTION("several takes: the ranges span all of them, the rest is the first take's") {
    Take wider = ramp_take();
    for (std::size_t f = 0; f < wider.frame_count(); ++f) wider.position(f, 0)[0] += 50.0;
    settings.rest = RestChoice{3, 3};
    const auto p = profile_of({&take, &wider}, settings, RangeChoice{});
    CHECK(vec(p["markers"][0]["rest"]) == std::vector<double>{3, 97, 5});
    CHECK(p["markers"][0]["max"][0].get<double>() == 150.0);
    CHECK(p["provenance"]["takes"].size() == 2);
    CHECK(p["provenance"]["takes"][1]["frames"] == 101);
  }
  SECTION("a marker missing at rest takes its nearest valid frame, with a warning") {
    Take gappy = ramp_take();
    romface_test::blank(gappy, 0, 0, 4);
    std::vector<std::string> warnings;
    const auto p = profile_of({&gappy}, settings, RangeChoice{}, &warnings);
    CHECK(vec(p["markers"][0]["rest"]) == std::vector<double>{4, 96, 5});
    REQUIRE(warnings.size() == 1);
    CHECK(warnings[0].find("marker \"A\" is missing at rest") != std::string::npos);
  }
}

TEST_CASE("profile: what the tools write loads in the runtime, with the same ranges") {
  const Take take = ramp_take();
  CleanSettings settings;
  settings.rest = RestChoice{20, 30};
  const auto p = profile_of({&take}, settings, RangeChoice{true, 1.0});
  romface_profile* profile = load_runtime(p.dump(2));
  REQUIRE(romface_profile_marker_count(profile) == 2);
  float rest[3], lo[3], hi[3];
  REQUIRE(romface_profile_marker_range(profile, 0, rest, lo, hi) == ROMFACE_OK);
  CHECK(rest[0] == 25.0f);
  CHECK(lo[0] == Approx(1.0));
  CHECK(hi[0] == Approx(99.0));
  CHECK(romface_profile_rate_hz(profile) == 100.0);
  CHECK(std::string(romface_profile_units(profile)) == "mm");
  romface_profile_destroy(profile);
}

TEST_CASE("profile: a stabilised, jaw-removed profile carries its references, and the runtime prepares raw frames as the tools cleaned them") {
  SyntheticFace face = romface_test::make_synthetic_face();
  const Take raw = face.take;
  CleanSettings settings;
  settings.max_gap = 5;
  settings.cutoff_hz = 20;
  settings.stable = kStable;
  settings.jaw = kJaw;
  settings.lower_lip = kLowerLip;
  settings.rest = RestChoice{0, 9};
  std::string error;
  CleanReport report;
  REQUIRE(romface::tools::clean_signal(face.take, settings, report, error));
  const Take filtered = face.take;
  nlohmann::json preparation;
  REQUIRE(romface::tools::preparation_profile(face.take, settings, preparation, error));
  REQUIRE(romface::tools::prepare_take(face.take, preparation, report, error));
  nlohmann::ordered_json p;
  REQUIRE(romface::tools::build_profile({&face.take}, {"face.trc"}, settings, preparation,
                                        RangeChoice{}, p, error));
  CHECK(p["format"] == "romface.profile");
  CHECK(p["stabilisation"]["markers"].size() == 8);
  CHECK(p["stabilisation"]["reference"].size() == 8);
  CHECK(p["hierarchy"]["method"] == "rigid");
  CHECK(p["hierarchy"]["jaw_reference"].size() == 3);
  CHECK(p["provenance"]["tool_version"] == "0.1.0");
  CleanSettings recorded;
  REQUIRE(romface::tools::cleaning_from_json(nlohmann::json(p["cleaning"]), recorded, error));
  CHECK(recorded == settings);

  romface_profile* profile = load_runtime(p.dump());
  CHECK(romface_profile_stable_marker_count(profile) == 8);
  std::vector<float> frame(face.markers * 3);
  double worst = 0;
  for (std::size_t f = 0; f < filtered.frame_count(); f += 13) {
    for (std::size_t c = 0; c < frame.size(); ++c) frame[c] = float(filtered.positions[f * frame.size() + c]);
    REQUIRE(romface_profile_prepare_frame(profile, frame.data(), frame.data(), face.markers, 1, nullptr) == ROMFACE_OK);
    for (std::size_t c = 0; c < frame.size(); ++c)
      worst = std::max(worst, std::abs(double(frame[c]) - face.take.positions[f * frame.size() + c]));
  }
  CHECK(worst == 0.0);  // the very same computation
  romface_profile_destroy(profile);
  (void)raw;
}

TEST_CASE("cleaning block: cleaning_from_json(cleaning_to_json(s)) == s") {
  CleanSettings s;
  SECTION("defaults") {}
  SECTION("everything") {
    s.max_gap = 12;
    s.cutoff_hz = 7.5;
    s.order = 6;
    s.stable = kStable;
    s.jaw = kJaw;
    s.lower_lip = kLowerLip;
    s.jaw_method = JawMethod::thesis;
    s.rest = RestChoice{10, 70};
  }
  SECTION("filter only") {
    s.cutoff_hz = 12;
    s.order = 2;
  }
  SECTION("the plain Butterworth") {
    s.cutoff_hz = 10;
    s.filter = FilterType::butterworth;
  }
  SECTION("stabilisation and a rest frame") {
    s.stable = {"a", "b", "c"};
    s.rest = RestChoice{42, 42};
  }
  const nlohmann::json block = romface::tools::cleaning_to_json(s);
  CleanSettings back;
  back.max_gap = 99;  // overwritten
  std::string error;
  REQUIRE(romface::tools::cleaning_from_json(block, back, error));
  CHECK(back == s);
  // Through text too (as bake reads it from the file).
  CleanSettings from_text;
  REQUIRE(romface::tools::cleaning_from_json(nlohmann::json::parse(block.dump()), from_text, error));
  CHECK(from_text == s);
}

TEST_CASE("cleaning block: errors name the JSON path and the culprit") {
  CleanSettings s;
  std::string error;
  auto fails = [&](const char* text) {
    const bool ok = romface::tools::cleaning_from_json(nlohmann::json::parse(text), s, error);
    CHECK_FALSE(ok);
    return error;
  };
  CHECK(fails(R"({"gap_fill": {"max_gapp": 3}})") ==
        "cleaning.gap_fill: unknown key \"max_gapp\" (did you mean \"max_gap\"?)");
  CHECK(fails(R"({"filter": {"cutoff_hz": 10, "order": "4"}})") ==
        "cleaning.filter.order: expected a non-negative integer");
  CHECK(fails(R"({"filter": {"cutoff_hz": 10, "order": 13}})") ==
        "cleaning.filter.order: must be between 1 and 12");
  CHECK(fails(R"({"filter": {"cutoff_hz": -1}})") == "cleaning.filter.cutoff_hz: must be positive");
  CHECK(fails(R"({"filter": {"type": "bessel", "cutoff_hz": 3}})") ==
        "cleaning.filter.type: \"bessel\" is not one of \"adaptive\", \"butterworth\"");
  CHECK(fails(R"({"hierarchy": {"method": "rigid", "jaw_markers": ["a", 3], "children": []}})") ==
        "cleaning.hierarchy.jaw_markers[1]: expected a non-empty marker name");
  CHECK(fails(R"({"rest": {"first_frame": 5, "last_frame": 2}})") ==
        "cleaning.rest.last_frame: is before first_frame");
  CHECK(fails(R"({"stabilisation": {}})") == "cleaning.stabilisation: missing \"markers\"");
  CHECK(fails(R"([1])") == "cleaning: expected an object");
  // Type errors say what was found, as the runtime's loaders do (runtime/shared/json_text.h).
  CHECK(fails(R"({"filter": {"cutoff_hz": "10"}})") ==
        "cleaning.filter.cutoff_hz: expected a number, found a string");
  CHECK(fails(R"({"filter": {"type": 2, "cutoff_hz": 3}})") ==
        "cleaning.filter.type: expected a string, found a number");
  CHECK(fails(R"({"filter": {"cutoff_hz": 3, "zero_phase": "yes"}})") ==
        "cleaning.filter.zero_phase: expected true or false, found a string");
  CHECK(fails(R"({"stabilisation": {"markers": {"a": 1}}})") ==
        "cleaning.stabilisation.markers: expected an array of marker names, found an object");
  // The example of docs/formats.md, comments and nulls are fine.
  REQUIRE(romface::tools::cleaning_from_json(
      nlohmann::json::parse(R"({"_note": 1, "filter": {"type": "butterworth", "order": 4, "cutoff_hz": 10}, "gap_fill": null})"),
      s, error));
  CHECK(s.cutoff_hz == 10.0);
  CHECK(s.max_gap == 0);
  CHECK(s.filter == FilterType::butterworth);
  // A profile written before the adaptive filter has no "type": it was a Butterworth.
  REQUIRE(romface::tools::cleaning_from_json(nlohmann::json::parse(R"({"filter": {"cutoff_hz": 8}})"), s, error));
  CHECK(s.filter == FilterType::butterworth);
  REQUIRE(romface::tools::cleaning_from_json(
      nlohmann::json::parse(R"({"filter": {"type": "adaptive", "cutoff_hz": 8}})"), s, error));
  CHECK(s.filter == FilterType::adaptive);
  // What is written says which.
  CleanSettings adaptive;
  adaptive.cutoff_hz = 10;
  CHECK(romface::tools::cleaning_to_json(adaptive)["filter"]["type"] == "adaptive");
}

TEST_CASE("profile range: with a percentile, eyelid markers keep their min/max (a blink is not a spike)") {
  using romface::tools::is_eyelid_marker;
  for (const char* lid : {"FaceRobot_LEyelidUpper", "REyelidLower", "Leye_Up", "Reye_Down", "UpperLid_L"})
    CHECK(is_eyelid_marker(lid));
  for (const char* other : {"Leye_Inside", "Reye_Outside", "FaceRobot_LOrbitalUpper", "Mouth_Up",
                            "FaceRobot_LipLower", "Chin"})
    CHECK_FALSE(is_eyelid_marker(other));

  // The fast-event actor blinks 6 times in 13.5 s: about 2 % of the frames, which percentile:2.5
  // treats as outliers.
  romface_test::FastEventOptions still;  // no head motion: the lid's lowest y is its blink
  still.head_motion = false;
  const romface_test::FastEventFace actor = romface_test::make_fast_event_face(still);
  Take take = actor.face.take;
  CleanSettings settings;  // raw positions: the ranges are the takes' own
  const std::size_t lid = actor.face.index("LEyelidUpper");
  const std::size_t cheek = actor.face.index("LPuffer");
  double lowest_lid = 1e300, lowest_cheek = 1e300;
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    lowest_lid = std::min(lowest_lid, take.position(f, lid)[1]);
    lowest_cheek = std::min(lowest_cheek, take.position(f, cheek)[1]);
  }
  const auto lid_min = [&](const nlohmann::ordered_json& p, std::size_t m) {
    return p["markers"][m]["min"][1].get<double>();
  };
  RangeChoice percentile{true, 2.5};
  std::vector<std::string> none;
  const auto p = profile_of({&take}, settings, percentile, &none);
  CHECK(none.empty());
  CHECK(lid_min(p, lid) == lowest_lid);     // the eyelid: absolute min
  CHECK(lid_min(p, cheek) > lowest_cheek);  // the others: the percentile
  const std::vector<std::string> kept = p["provenance"]["range"]["minmax_markers"];
  CHECK(kept == std::vector<std::string>{"FaceRobot_LEyelidLower", "FaceRobot_LEyelidUpper",
                                         "FaceRobot_REyelidLower", "FaceRobot_REyelidUpper"});
  // Opting out: the lid's blink is cut out of its range like any rare extreme.
  percentile.eyelids_minmax = false;
  std::vector<std::string> warnings;
  const auto cut = profile_of({&take}, settings, percentile, &warnings);
  CHECK(lid_min(cut, lid) > lowest_lid + 3.0);  // mm short of closed
  // ... and the profile warns, for each eyelid.
  REQUIRE(warnings.size() == 4);
  CHECK(warnings[0].find("eyelid marker \"FaceRobot_LEyelidLower\": percentile:2.5 cuts ") == 0);
  CHECK(warnings[1].find("mm off its extremes (a blink is a rare extreme, not a spike: the lid "
                         "would stop short of closed); --minmax-markers auto keeps them") !=
        std::string::npos);
  CHECK_FALSE(cut["provenance"]["range"].contains("minmax_markers"));
  // A listed marker keeps min/max too.
  percentile.minmax_markers = {"FaceRobot_LPuffer"};
  const auto listed = profile_of({&take}, settings, percentile);
  CHECK(lid_min(listed, cheek) == lowest_cheek);
  CHECK(lid_min(listed, lid) > lowest_lid + 3.0);
  // Without a percentile nothing changes: min/max everywhere, nothing recorded.
  const auto minmax = profile_of({&take}, settings, RangeChoice{});
  CHECK(lid_min(minmax, lid) == lowest_lid);
  CHECK_FALSE(minmax["provenance"]["range"].contains("minmax_markers"));
}

TEST_CASE("check_settings: more than 64 stable or jaw markers are refused (the rigid fit's limit)") {
  SyntheticFace face = romface_test::make_synthetic_face();
  // 65 extra markers, so the lists name markers the take has.
  romface::tools::Take& take = face.take;
  const std::size_t frames = take.frame_count(), old_markers = take.marker_count();
  const std::size_t new_markers = old_markers + 65;
  std::vector<double> positions(frames * new_markers * 3, 1.0);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t c = 0; c < old_markers * 3; ++c)
      positions[f * new_markers * 3 + c] = take.positions[f * old_markers * 3 + c];
  std::vector<std::string> extra;
  for (std::size_t m = 0; m < 65; ++m) extra.push_back("Extra" + std::to_string(m));
  std::vector<std::string> names = take.marker_names;
  names.insert(names.end(), extra.begin(), extra.end());
  take.resize(frames, new_markers);
  take.marker_names = names;
  std::copy(positions.begin(), positions.end(), take.positions.begin());
  CleanSettings s;
  std::string error;
  s.stable = extra;
  CHECK_FALSE(romface::tools::check_settings(take, s, error));
  CHECK(error == "stable markers: 65 given, at most 64 (the rigid fit's limit)");
  s.stable.pop_back();  // 64: accepted
  CHECK(romface::tools::check_settings(take, s, error));
  s.stable.clear();
  s.jaw = extra;
  s.lower_lip = {"FaceRobot_Chin"};
  CHECK_FALSE(romface::tools::check_settings(take, s, error));
  CHECK(error == "jaw markers: 65 given, at most 64 (the rigid fit's limit)");
  CHECK(romface::tools::kMaxFitMarkers == 64);
}

TEST_CASE("check_settings: unknown markers get a suggestion, rest and filter are checked against the take") {
  const SyntheticFace face = romface_test::make_synthetic_face();
  CleanSettings s;
  std::string error;
  s.stable = {"FaceRobot_LEar", "FaceRobot_REar", "FaceRobot_LForhead"};
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error == "stable marker \"FaceRobot_LForhead\" is not in the take (did you mean \"FaceRobot_LForehead\"?)");
  s.stable = {"FaceRobot_LEar", "FaceRobot_REar", "Zygomatic"};
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error == "stable marker \"Zygomatic\" is not in the take");
  s.stable = {"FaceRobot_LEar", "FaceRobot_REar", "FaceRobot_LEar"};
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error == "stable marker \"FaceRobot_LEar\" is listed twice");
  s.stable.clear();
  s.rest = RestChoice{600, 600};
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error == "rest frame 600 is outside the take (frames 0..599)");
  s.rest = RestChoice{590, 610};
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error == "rest frames 590..610 is outside the take (frames 0..599)");
  s.rest = RestChoice{};
  s.cutoff_hz = 60;
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error.find("low-pass filter: ") == 0);
  s.cutoff_hz = 0;
  s.jaw = kJaw;
  s.lower_lip = {"FaceRobot_Chin"};
  CHECK_FALSE(romface::tools::check_settings(face.take, s, error));
  CHECK(error == "lower-lip marker \"FaceRobot_Chin\" is also a jaw marker");
}

namespace {
bool same_bits(const Take& a, const Take& b) {
  if (a.positions.size() != b.positions.size()) return false;
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    const double x = a.positions[i], y = b.positions[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("clean_signal: short takes, filter or gap fill alone, still the per-axis result") {
  struct Case {
    std::size_t frames;
    std::size_t max_gap;
    double cutoff;
  };
  // 10 frames < the order-3 padding (12): every axis goes alone; 40 frames: lanes.
  for (const FilterType type : {FilterType::butterworth, FilterType::adaptive})
  for (const Case c : {Case{10, 3, 15.0}, Case{40, 3, 15.0}, Case{40, 3, 0.0}, Case{40, 0, 15.0}}) {
    INFO(romface::tools::filter_type_name(type) << ", frames " << c.frames << ", max_gap "
                                                << c.max_gap << ", cutoff " << c.cutoff);
    romface_test::SyntheticFaceOptions options;
    options.frames = c.frames;
    SyntheticFace face = romface_test::make_synthetic_face(options);
    romface_test::blank(face.take, 2, 3, 2);   // fillable
    romface_test::blank(face.take, 9, 1, 30 < c.frames ? 30 : 5);  // too long
    Take expected = face.take;
    const romface::tools::GapFillStats stats = romface::tools::fill_gaps_cubic(expected, c.max_gap, nullptr);
    romface::tools::FilterStats filter;
    std::string error;
    if (c.cutoff > 0) REQUIRE(lowpass_take_as(expected, type, 3, c.cutoff, filter, error));
    CleanSettings settings;
    settings.max_gap = c.max_gap;
    settings.cutoff_hz = c.cutoff;
    settings.order = 3;
    settings.filter = type;
    CleanReport report;
    REQUIRE(romface::tools::clean_signal(face.take, settings, report, error));
    CHECK(report.gaps_filled == stats.gaps_filled);
    CHECK(report.gaps_left == stats.gaps_left);
    CHECK(report.filter_runs == filter.runs_filtered + filter.runs_short_padding);
    CHECK(report.filter_runs_short == filter.runs_short_padding);
    CHECK(same_bits(face.take, expected));
  }
}

TEST_CASE("clean, prepare and profile give the same bits and reports on any number of threads") {
  SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 3, 20, 4);
  romface_test::blank(face.take, 30, 300, 25);
  CleanSettings settings;
  settings.max_gap = 8;
  settings.cutoff_hz = 12;
  settings.stable = kStable;
  settings.jaw = {"FaceRobot_Chin", "FaceRobot_LJawEnd", "FaceRobot_RJawEnd"};
  settings.lower_lip = {"FaceRobot_LipLower", "FaceRobot_LLipLowerBend", "FaceRobot_RLipLowerBend"};
  settings.rest = RestChoice{0, 9};
  auto run = [&](romface::tools::Parallel* parallel, Take& take, CleanReport& report,
                 nlohmann::ordered_json& profile) {
    take = face.take;
    report = CleanReport{};
    std::string error;
    REQUIRE(romface::tools::clean_take(take, settings, nullptr, report, error, {}, parallel));
    nlohmann::json preparation;
    Take again = face.take;
    CleanReport unused;
    REQUIRE(romface::tools::clean_signal(again, settings, unused, error, parallel));
    REQUIRE(romface::tools::preparation_profile(again, settings, preparation, error));
    REQUIRE(romface::tools::build_profile({&take}, {"take.trc"}, settings, preparation,
                                          RangeChoice{true, 0.5}, profile, error, nullptr, parallel));
  };
  Take serial, threaded;
  CleanReport serial_report, threaded_report;
  nlohmann::ordered_json serial_profile, threaded_profile;
  run(nullptr, serial, serial_report, serial_profile);
  for (unsigned threads : {1u, 2u, 3u, 8u}) {
    INFO(threads << " threads");
    romface::tools::Parallel pool(threads);
    CHECK(pool.threads() == threads);
    run(&pool, threaded, threaded_report, threaded_profile);
    CHECK(same_bits(serial, threaded));
    CHECK(threaded_report.gaps.size() == serial_report.gaps.size());
    CHECK(threaded_report.gaps_filled == serial_report.gaps_filled);
    CHECK(threaded_report.filter_runs == serial_report.filter_runs);
    CHECK(threaded_report.frames_stabilised == serial_report.frames_stabilised);
    CHECK(threaded_report.stabilise_rms == serial_report.stabilise_rms);
    CHECK(threaded_profile.dump() == serial_profile.dump());
  }
  CHECK(serial_report.frames_stabilised == face.take.frame_count());
}

TEST_CASE("Parallel: every item once, the caller's exception rethrown, the pool reusable") {
  romface::tools::Parallel pool(3);
  std::vector<int> hits(1000, 0);
  pool.for_each(hits.size(), 7, [&](std::size_t begin, std::size_t end, unsigned worker) {
    REQUIRE(worker < 3);
    for (std::size_t i = begin; i < end; ++i) ++hits[i];
  });
  CHECK(std::count(hits.begin(), hits.end(), 1) == 1000);
  CHECK_THROWS_WITH(pool.for_each(100, 1,
                                  [&](std::size_t begin, std::size_t, unsigned) {
                                    if (begin == 42) throw std::runtime_error("item 42");
                                  }),
                    "item 42");
  std::atomic<std::size_t> sum{0};
  pool.for_each(10, 3, [&](std::size_t begin, std::size_t end, unsigned) { sum += end - begin; });
  CHECK(sum == 10);
}

TEST_CASE("profile percentiles equal numpy's linear percentile of the sorted samples, exactly") {
  // Tails (0.5 / 99.5) go through a bounded heap, middle ranks through nth_element: both must be
  // the exact order statistics. Duplicates, gaps (NaN) and two takes included.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coarse(-40, 40);  // many ties
  std::normal_distribution<double> fine(0.0, 10.0);
  Take a, b;
  for (Take* t : {&a, &b}) {
    const std::size_t frames = t == &a ? 3001 : 1234;
    t->marker_names = {"M", "N"};
    t->resize(frames, 2);
    t->data_rate_hz = t->camera_rate_hz = 100.0;
    for (std::size_t f = 0; f < frames; ++f) {
      t->frame_numbers[f] = long(f) + 1;
      t->times[f] = double(f) / 100.0;
      double* m = t->position(f, 0);
      m[0] = fine(rng);
      m[1] = double(coarse(rng));
      m[2] = f % 97 == 5 ? std::nan("") : fine(rng) * 1e-3 + 7.0;
      double* n = t->position(f, 1);
      n[0] = n[1] = n[2] = double(f % 13);
    }
  }
  auto numpy_percentile = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    const double rank = p / 100.0 * double(v.size() - 1);
    const std::size_t below = static_cast<std::size_t>(std::floor(rank));
    const double fraction = rank - double(below);
    if (fraction == 0.0 || below + 1 >= v.size()) return v[below];
    const double diff = v[below + 1] - v[below];  // numpy's _lerp
    return fraction >= 0.5 ? v[below + 1] - diff * (1.0 - fraction) : v[below] + diff * fraction;
  };
  CleanSettings settings;
  settings.rest = RestChoice{0, 0};
  for (double p : {0.0, 0.05, 0.5, 2.0, 7.5, 25.0, 49.5}) {
    INFO("p = " << p);
    const auto profile = profile_of({&a, &b}, settings, RangeChoice{true, p});
    for (std::size_t m = 0; m < 2; ++m)
      for (std::size_t k = 0; k < 3; ++k) {
        std::vector<double> samples;
        for (const Take* t : {&a, &b})
          for (std::size_t f = 0; f < t->frame_count(); ++f)
            if (!std::isnan(t->position(f, m)[k])) samples.push_back(t->position(f, m)[k]);
        const double rest = a.position(0, m)[k];
        const double low = std::min(numpy_percentile(samples, p), rest);
        const double high = std::max(numpy_percentile(samples, 100.0 - p), rest);
        CHECK(profile["markers"][m]["min"][k].get<double>() == low);
        CHECK(profile["markers"][m]["max"][k].get<double>() == high);
      }
  }
}

TEST_CASE("range choice: minmax and percentile:P") {
  RangeChoice r;
  std::string error;
  REQUIRE(romface::tools::range_choice_from_string("percentile:0.5", r, error));
  CHECK(r.percentile);
  CHECK(r.p == 0.5);
  CHECK(romface::tools::range_choice_to_string(r) == "percentile:0.5");
  REQUIRE(romface::tools::range_choice_from_string("minmax", r, error));
  CHECK_FALSE(r.percentile);
  for (const char* bad : {"percentile", "percentile:", "percentile:50", "percentile:-1",
                          "percentile:abc", "percentile:1x", "max", "percentile: 1",
                          "percentile:0x10", "percentile:inf", "percentile:nan", "percentile:0x1p-2"}) {
    INFO(bad);
    CHECK_FALSE(romface::tools::range_choice_from_string(bad, r, error));
    CHECK(error.find("expected minmax or percentile:P") != std::string::npos);
  }
}

TEST_CASE("closest_name suggests near names only") {
  const std::vector<std::string> names{"FaceRobot_Chin", "FaceRobot_LJawEnd", "FaceRobot_RJawEnd"};
  CHECK(romface::tools::closest_name(names, "FaceRobot_chin") == "FaceRobot_Chin");
  CHECK(romface::tools::closest_name(names, "FaceRobot_LJwaEnd") == "FaceRobot_LJawEnd");
  CHECK(romface::tools::closest_name(names, "Nose").empty());
}

TEST_CASE("clean_signal equals the Take-level gap fill and low-pass (blocked by columns)") {
  for (const FilterType type : {FilterType::butterworth, FilterType::adaptive}) {
  INFO(romface::tools::filter_type_name(type));
  SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 3, 20, 4);
  romface_test::blank(face.take, 30, 300, 25);
  romface_test::blank(face.take, 36, 590, 10);
  face.take.position(100, 12)[1] = std::nan("");  // one axis only
  Take expected = face.take;
  std::vector<romface::tools::Gap> gaps;
  const romface::tools::GapFillStats stats = romface::tools::fill_gaps_cubic(expected, 8, &gaps);
  romface::tools::FilterStats filter;
  std::string error;
  REQUIRE(lowpass_take_as(expected, type, 3, 15.0, filter, error));
  CleanSettings settings;
  settings.max_gap = 8;
  settings.cutoff_hz = 15;
  settings.order = 3;
  settings.filter = type;
  CleanReport report;
  REQUIRE(romface::tools::clean_signal(face.take, settings, report, error));
  CHECK(report.gaps_filled == stats.gaps_filled);
  CHECK(report.gaps_left == stats.gaps_left);
  CHECK(report.samples_filled == stats.samples_filled);
  CHECK(report.filter_runs == filter.runs_filtered + filter.runs_short_padding);
  REQUIRE(report.gaps.size() == gaps.size());
  for (std::size_t g = 0; g < gaps.size(); ++g) {
    CHECK(report.gaps[g].marker == gaps[g].marker);
    CHECK(report.gaps[g].axis == gaps[g].axis);
    CHECK(report.gaps[g].start == gaps[g].start);
    CHECK(report.gaps[g].length == gaps[g].length);
  }
  std::size_t different = 0;
  for (std::size_t i = 0; i < expected.positions.size(); ++i) {
    const double a = expected.positions[i], b = face.take.positions[i];
    different += (a == b || (std::isnan(a) && std::isnan(b))) ? 0 : 1;
  }
  CHECK(different == 0);
  }
}
