// Issue 25's round trip through the bundled MakeHuman head (tests/support/roundtrip.h): the
// per-bone `rom` method, the whole-face `solve` against it on the same take (the markers attached
// where they ride the skin), the solve's robustness, and the harness's own checks. Uses
// samples/data only. The full table: build/bench/bench_roundtrip rom solve --attachments.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "roundtrip.h"
#include "sample_data.h"

namespace {

using romface_roundtrip::RoundTripOptions;
using romface_roundtrip::RoundTripResult;

const RoundTripResult& rom_result() {
  static const RoundTripResult result = [] {
    RoundTripOptions options;
    options.sample_data_dir = romface_test::kSampleData;
    options.method = ROMFACE_METHOD_ROM;
    return romface_roundtrip::run_round_trip(options);
  }();
  return result;
}

RoundTripOptions solve_options() {
  RoundTripOptions options;
  options.sample_data_dir = romface_test::kSampleData;
  options.method = ROMFACE_METHOD_SOLVE;
  options.edit_mapping = romface_roundtrip::add_skin_attachments;
  return options;
}

const RoundTripResult& solve_result() {
  static const RoundTripResult result = romface_roundtrip::run_round_trip(solve_options());
  return result;
}

}  // namespace

TEST_CASE("round trip, solve: the skin at most half as far from the truth as rom's, no bone worse") {
  const RoundTripResult& rom = rom_result();
  const RoundTripResult& solve = solve_result();
  std::printf("%s", romface_roundtrip::format_result(solve, "solve").c_str());
  INFO("skin RMS / p99 mm: rom " << rom.skin_rms_mm << " / " << rom.skin_p99_mm << ", solve "
                                 << solve.skin_rms_mm << " / " << solve.skin_p99_mm);
  CHECK(solve.skin_rms_mm <= 0.5 * rom.skin_rms_mm);
  CHECK(solve.skin_p99_mm <= 0.5 * rom.skin_p99_mm);
  INFO("bones RMS / p99 %: rom " << rom.bones_rms_pct << " / " << rom.bones_p99_pct << ", solve "
                                 << solve.bones_rms_pct << " / " << solve.bones_p99_pct);
  CHECK(solve.bones_rms_pct <= rom.bones_rms_pct);
  CHECK(solve.bones_p99_pct <= rom.bones_p99_pct);
  CHECK(solve.limit_violations == 0);
  REQUIRE(solve.bones.size() == rom.bones.size());
  for (size_t b = 0; b < rom.bones.size(); ++b) {
    INFO(rom.bones[b].bone << ": rom " << rom.bones[b].rms_pct << " %, solve "
                           << solve.bones[b].rms_pct << " %");
    CHECK(solve.bones[b].rms_pct <= rom.bones[b].rms_pct + 1.0);  // the aim
  }
}

// The wrong markers as the solver meets them, in the cleaned take (the bake's low-pass would first
// turn a swap's jumps into 0.1 s ramps through plausible places). The largest move of any channel
// from the clean solve, as a share of its range, over `channels` (all when empty).
static double moved_by(const std::function<void(romface::tools::Take&)>& corrupt,
                const std::vector<std::string>& except_bones = {}) {
  RoundTripOptions options = solve_options();
  options.corrupt_cleaned = corrupt;
  const RoundTripResult corrupted = romface_roundtrip::run_round_trip(options);
  CHECK(corrupted.limit_violations == 0);
  const RoundTripResult& clean = solve_result();
  const size_t n = clean.specs.size();
  double most = 0.0;
  for (size_t s = 0; s < n; ++s) {
    if (std::find(except_bones.begin(), except_bones.end(), clean.specs[s].bone) !=
        except_bones.end())
      continue;
    for (size_t f = 0; f < clean.frames; ++f)
      most = std::max(most, std::fabs(clean.solved[f * n + s] - corrupted.solved[f * n + s]) /
                                (clean.specs[s].max - clean.specs[s].min));
  }
  return most;
}

// Two lower-lip markers swapped for 30 frames: each beyond its outlier gate and within the other's,
// so the solver reads them back before any method sees them: every bone posed as from the clean
// take, to the bit, for both methods (the fit's own read-back, before the gate, left 4.4 % here
// and 3.9-7.9 % over 11 windows; rom's 26-47 %).
TEST_CASE("round trip: two lip markers swapped for 30 frames are read back, both methods") {
  for (const romface_method method : {ROMFACE_METHOD_ROM, ROMFACE_METHOD_SOLVE}) {
    INFO((method == ROMFACE_METHOD_ROM ? "rom" : "solve"));
    RoundTripOptions options = solve_options();
    options.method = method;
    const std::vector<double> clean = romface_roundtrip::run_round_trip(options).solved;
    options.corrupt_cleaned = [](romface::tools::Take& take) {
      romface_roundtrip::swap_markers(take, "Mouth_DownL", "Mouth_DownR", 300, 30);
    };
    const std::vector<double> swapped = romface_roundtrip::run_round_trip(options).solved;
    REQUIRE(clean.size() == swapped.size());
    size_t differ = 0;
    for (size_t i = 0; i < clean.size(); ++i) differ += clean[i] != swapped[i] ? 1u : 0u;
    CHECK(differ == 0);
  }
}

// A ghost is refused by the solver's outlier gate (romface_solver_desc.outlier_gate) and left out
// as a missing marker is; the bone it drove (its own marker, risorius03.L) is then seen only
// through the skin its neighbours' markers share, and moves more than the others: exactly as much
// as with the marker missing (5.8 % here; 3.6-6.9 % over 11 windows of the take, rom 14-40 %:
// docs/method.md 4.9).
TEST_CASE("round trip, solve: a 20 mm ghost for 30 frames moves no other bone 5 % of its range") {
  const auto ghost = [](romface::tools::Take& take) {
    romface_roundtrip::offset_marker(take, "Lcheek_Up", {0.0, 20.0, 0.0}, 600, 30);
  };
  const double others = moved_by(ghost, {"risorius03.L"});
  const double all = moved_by(ghost);
  INFO("largest move from the clean solve: " << 100 * others << " % (other bones), "
                                             << 100 * all << " % (all)");
  CHECK(others <= 0.05);
  CHECK(all <= 0.1);  // 5.8 % measured, on risorius03.L (the others 3.5 %)
}

// The gate makes a ghost exactly a gap, for both methods: the same poses, to the bit, as with the
// marker missing. Before it, a ghost on the upper lip's side or a lower lid was read as skin
// motion by a small gain (the lid's 20 mm became plausible millimetres): Mouth_UpL1's ghost moved
// oris03.L 58 % of its range (missing: 21.6 %), Reye_Down's its lid 83 % (missing: 59 %).
TEST_CASE("round trip: a 20 mm ghost poses every bone as the marker missing would, both methods") {
  for (const romface_method method : {ROMFACE_METHOD_ROM, ROMFACE_METHOD_SOLVE}) {
    for (const char* marker : {"Lcheek_Up", "Mouth_UpL1", "Reye_Down"}) {
      INFO((method == ROMFACE_METHOD_ROM ? "rom" : "solve") << ", " << marker);
      RoundTripOptions options = solve_options();
      options.method = method;
      const auto solved = [&](const glm::dvec3& offset) {
        options.corrupt_cleaned = [&](romface::tools::Take& take) {
          romface_roundtrip::offset_marker(take, marker, offset, 600, 30);
        };
        return romface_roundtrip::run_round_trip(options).solved;
      };
      const double gone = std::numeric_limits<double>::quiet_NaN();
      const std::vector<double> ghost = solved({0.0, 20.0, 0.0}), missing = solved({gone, gone, gone});
      REQUIRE(ghost.size() == missing.size());
      size_t differ = 0;
      for (size_t i = 0; i < ghost.size(); ++i) differ += ghost[i] != missing[i] ? 1u : 0u;
      CHECK(differ == 0);
    }
  }
}

// A marker missing for 30 frames: the solver holds it, then eases it to rest, for rom; the fit
// leaves it out, lets the other markers on its skin say where its bones are, and reads it again
// from its first sample back (rom's input blends in). Its own bone moves most (12.7 % for
// Lcheek_Up's risorius03.L and 48.9 % for Mouth_Lend's levator05.L when the hold and ease were
// fitted as if they were samples; 7.8 % for Mouth_Lend while the fit left out the blend back).
TEST_CASE("round trip, solve: a marker missing for 30 frames moves no bone 8 % of its range") {
  for (const char* marker : {"Lcheek_Up", "Mouth_Lend"}) {
    const double gone = std::numeric_limits<double>::quiet_NaN();
    const double moved = moved_by([marker, gone](romface::tools::Take& take) {
      romface_roundtrip::offset_marker(take, marker, {gone, gone, gone}, 600, 30);
    });
    INFO(marker << " missing: largest move from the clean solve " << 100 * moved << " % of a range");
    CHECK(moved <= 0.08);  // 5.8 % (risorius03.L), 5.8 % (levator05.L) measured
  }
}

TEST_CASE("round trip, rom: every bone stays inside its limits on every frame") {
  const RoundTripResult& r = rom_result();
  REQUIRE(r.frames == 1200);  // 20 s at 60 Hz
  REQUIRE(r.bones.size() == 19);
  for (const auto& bone : r.bones) {
    INFO(bone.bone);
    CHECK(bone.limit_violations == 0);
  }
  CHECK(r.limit_violations == 0);
}

TEST_CASE("round trip, rom: the face's skin comes back nearer the truth than rest is") {
  const RoundTripResult& r = rom_result();
  std::printf("%s", romface_roundtrip::format_result(r, "rom").c_str());
  REQUIRE(r.face_vertex_count > 1000);
  REQUIRE(std::isfinite(r.skin_rms_mm));
  REQUIRE(std::isfinite(r.skin_p99_mm));
  CHECK(r.skin_true_motion_rms_mm > 0.5);
  CHECK(r.skin_rms_mm < r.skin_true_motion_rms_mm);
  CHECK(r.skin_p99_mm >= r.skin_rms_mm);
  CHECK(std::isfinite(r.bones_rms_pct));
  // Every bone follows its truth (a retarget that helps): positively correlated on average.
  for (const auto& bone : r.bones) {
    INFO(bone.bone << " correlation " << bone.correlation);
    CHECK(bone.correlation > 0.0);
  }
}

TEST_CASE("round trip harness: markers ride the skin as the head's own skinning moves it") {
  const RoundTripResult& r = rom_result();
  // The LBS of the rest pose gives each marker's skin point back.
  CHECK(r.rest_lbs_error_m < 1e-6);
  // The harness's double LBS agrees with the tools' SkeletonPoser (float) on every vertex.
  CHECK(r.lbs_vs_poser_error_m < 1e-5);
  // Every marker has a skin point with the skinning's own weights (at most 8, summing to 1), on
  // the skin where the registration put it: the fit's RMS is a few millimetres (the nose's two
  // markers stand 10-12 mm off this head's nose).
  REQUIRE(r.scene.attachments.size() == 41);
  CHECK(r.scene.fit_rms_m < 0.005);
  for (const auto& a : r.scene.attachments) {
    INFO(a.marker << " " << a.distance * 1e3 << " mm from its skin point");
    CHECK(a.distance < 0.015);
    REQUIRE(!a.joints.empty());
    CHECK(a.joints.size() <= 8);
    double sum = 0.0;
    for (double w : a.weights) sum += w;
    CHECK(sum == Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("round trip harness: the stable markers the skin keeps still, and the one it moves") {
  const RoundTripResult& r = rom_result();
  // The bundled profile stabilises by NoseTop, NoseHead, Leye_Inside, Reye_Inside. On this head
  // NoseHead (the nose tip) is weighted to levator06.L/.R, which the mapping drives: it moves,
  // and the stabilisation takes part of the nose's motion for the head's (bench_roundtrip
  // --no-stabilise measures without). The other three stay within the noise.
  REQUIRE(r.stable_motion_mm.size() == 4);
  for (const auto& [marker, mm] : r.stable_motion_mm) {
    INFO(marker << " moves " << mm << " mm");
    if (marker == "NoseHead") CHECK(mm > 0.5);
    else CHECK(mm < 0.1);
  }
}

TEST_CASE(
    "round trip harness: the ROM take reaches every limit, the profile's rest is the skin's") {
  const RoundTripResult& r = rom_result();
  CHECK(r.rom_reach_min == Approx(1.0).epsilon(1e-12));
  // The profile built from the ROM take rests where the virtual markers rest, within the noise
  // (0.05 mm per coordinate, averaged over the 30 rest frames; the stabilisation's fit adds some).
  CHECK(r.profile_rest_error_mm < 0.1);
  CHECK(r.performance_contact_shortfall == 0);
}

TEST_CASE("round trip harness: deterministic, and its hooks reach the rig and the solve") {
  const RoundTripResult& clean = rom_result();
  RoundTripOptions options;
  options.sample_data_dir = romface_test::kSampleData;
  SECTION("the same options give the same bits") {
    const RoundTripResult again = romface_roundtrip::run_round_trip(options);
    CHECK(again.solved == clean.solved);
    CHECK(again.truth == clean.truth);
    CHECK(again.skin_rms_mm == clean.skin_rms_mm);
  }
  SECTION("a mapping edit: the jaw opens at most 7 degrees, in the truth and the solve") {
    options.edit_mapping = [](nlohmann::json& mapping, const romface_roundtrip::RoundTripScene&) {
      mapping["bones"][0]["rotation"][0]["max_deg"] = 7;
    };
    const RoundTripResult r = romface_roundtrip::run_round_trip(options);
    REQUIRE(r.specs[0].label() == "jaw r0");
    CHECK(r.specs[0].max == 7.0);
    double widest = 0.0, widest_true = 0.0;
    for (size_t f = 0; f < r.frames; ++f) {
      widest = std::max(widest, r.solved[f * r.specs.size()]);
      widest_true = std::max(widest_true, r.truth[f * r.specs.size()]);
    }
    CHECK(widest_true <= 7.0);
    CHECK(widest <= 7.0 + 1e-4);
    CHECK(widest > 0.5 * widest_true);
    CHECK(r.limit_violations == 0);
  }
  SECTION("a corrupted performance: two lower-lip sides swapped, a 20 mm ghost on a cheek") {
    options.corrupt_performance = [](romface::tools::Take& take) {
      romface_roundtrip::swap_markers(take, "Mouth_DownL", "Mouth_DownR", 300, 30);
      romface_roundtrip::offset_marker(take, "Lcheek_Up", {0.0, 20.0, 0.0}, 600, 30);
    };
    const RoundTripResult r = romface_roundtrip::run_round_trip(options);
    REQUIRE(r.truth == clean.truth);
    const auto moved = [&](const std::string& label, size_t first, size_t last) {
      size_t s = 0;
      while (r.specs[s].label() != label) ++s;
      double most = 0.0;
      for (size_t f = first; f < last; ++f)
        most = std::max(most, std::fabs(r.solved[f * r.specs.size() + s] -
                                        clean.solved[f * r.specs.size() + s]) /
                                  (r.specs[s].max - r.specs[s].min));
      return most;
    };
    CHECK(moved("oris07.L tx", 300, 330) > 0.05);
    CHECK(moved("risorius03.L ty", 600, 630) > 0.05);
    CHECK(moved("risorius03.L ty", 900, 1200) < 1e-4);
  }
}

TEST_CASE("round trip harness: the skin points as the mapping's attachments block") {
  const RoundTripResult& r = rom_result();
  nlohmann::json mapping = {{"attachments", "old"}};
  romface_roundtrip::add_skin_attachments(mapping, r.scene);
  const nlohmann::json& block = mapping.at("attachments");
  CHECK(block.at("fit_rms").get<double>() == r.scene.fit_rms_m);
  REQUIRE(block.at("markers").size() == 41);
  const nlohmann::json& first = block.at("markers")[0];
  const romface_roundtrip::SkinAttachment& a = r.scene.attachments[0];
  CHECK(first.at("marker") == a.marker);
  CHECK(first.at("position")[1].get<double>() == a.rest.y);
  CHECK(first.at("weights").size() == a.bones.size());
  CHECK(first.at("weights").at(a.bones[0]).get<double>() == a.weights[0]);
  CHECK(first.at("distance").get<double>() == a.distance);
}
