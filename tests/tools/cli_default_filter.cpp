// Issue 24, item 4: `profile` and `clean` run the default low-pass when no --cutoff is given
// (10 Hz, order 4, adaptive, on takes at 40 Hz and above; none below), record it, and
// `--cutoff 0` / `--no-filter` turn it off.
//
// The take with known noise is the issue-10 actor (synthetic_face.h, make_fast_event_face: blinks,
// lip closures, head motion, 0.15 mm white jitter over a known truth) at 120 Hz; its rest jitter is
// the RMS frame-to-frame change of the error from truth over its rest segment (as
// tests/tools/fast_events.cpp measures it).
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "clean.h"
#include "run_process.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "trc.h"

using nlohmann::json;
using romface::tools::Take;
using romface::tools::TakeError;

namespace {

const romface_test::TempDir kTemp("cli_default_filter");  // per process: cases run in parallel

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }
std::string tmp(const std::string& name) { return kTemp.file(name); }

json read_json(const std::string& path) {
  return json::parse(romface_test::read_text_file(path));
}

Take read_trc(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_trc(path, take, error);
  INFO(error.message);
  REQUIRE(ok);
  return take;
}

std::string write_take(const std::string& name, const Take& take) {
  const std::string path = tmp(name);
  TakeError error;
  REQUIRE(romface::tools::save_trc(path, take, error));
  return path;
}

// The actor's rest jitter in `take` (its frames and markers).
double rest_jitter(const romface_test::FastEventFace& actor, const Take& take) {
  const auto frame = [&](double s) { return std::size_t(std::lround(s * take.data_rate_hz)); };
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = frame(actor.rest_first_s); f < frame(actor.rest_last_s); ++f)
    for (std::size_t m = 0; m < take.marker_count(); ++m)
      for (int k = 0; k < 3; ++k) {
        const double e0 = take.position(f, m)[k] - actor.truth.position(f, m)[k];
        const double e1 = take.position(f + 1, m)[k] - actor.truth.position(f + 1, m)[k];
        if (!std::isfinite(e0) || !std::isfinite(e1)) continue;
        sum += (e1 - e0) * (e1 - e0);
        ++n;
      }
  REQUIRE(n > 0);
  return std::sqrt(sum / double(n));
}

// The upper lids' deepest closure in the blinks (the lower of the two lids, fraction of the
// true closed displacement, per full blink): fast_events.cpp's measure (a) on world positions,
// taken into the head frame by the actor's known head motion.
std::vector<double> blink_peaks(const romface_test::FastEventFace& actor, const Take& take) {
  const romface_test::Vec3 closed = romface_test::lid_closed_offset();
  const double length = std::sqrt(romface_test::dot(closed, closed));
  const romface_test::Vec3 unit = romface_test::scale(closed, 1.0 / length);
  const std::size_t lids[] = {actor.face.index("LEyelidUpper"), actor.face.index("REyelidUpper")};
  const auto frame = [&](double s) {
    return std::min(take.frame_count() - 1, std::size_t(std::lround(s * take.data_rate_hz)));
  };
  std::vector<double> out;
  for (const romface_test::FastEvent& e : actor.events) {
    if (e.kind != romface_test::FastEventKind::blink || e.closure < 0.95) continue;
    double worst = 1e9;
    for (std::size_t m : lids) {
      double peak = -1e9;
      for (std::size_t f = frame(e.start_s - 0.05); f <= frame(e.end_s + 0.05); ++f) {
        const romface_test::Vec3 p = actor.local(take, f, m);
        if (std::isfinite(p[0]))
          peak = std::max(peak, romface_test::dot(romface_test::sub(p, actor.rest_local(m)), unit));
      }
      worst = std::min(worst, peak / (e.closure * length));
    }
    out.push_back(worst);
  }
  return out;
}

struct Run {
  romface_test::ProcessResult result;
  json profile;
  Take cleaned;
};

// `romface profile TAKE -o P.json --clean-out DIR EXTRA`: its output, the profile and the cleaned
// take.
Run profile_of(const std::string& take, const std::string& name, const std::string& extra) {
  const std::string out = tmp(name + ".profile.json");
  const std::string folder = tmp(name + ".clean");
  std::filesystem::create_directories(folder);
  Run run;
  run.result = romface_test::run_process(cli() + " profile " + q(take) + " -o " + q(out) +
                                         " --clean-out " + q(folder) + " --max-gap 10" + extra);
  INFO(run.result.out << run.result.err);
  REQUIRE(run.result.exit_code == 0);
  run.profile = read_json(out);
  run.cleaned = read_trc(folder + "/" + std::filesystem::path(take).stem().string() + ".clean.trc");
  return run;
}

romface_test::FastEventFace actor_at(double rate_hz) {
  romface_test::FastEventOptions options;
  options.rate_hz = rate_hz;
  return romface_test::make_fast_event_face(options);
}

// Sample for sample the same (missing where the other is missing).
bool same_positions(const Take& a, const Take& b) {
  if (a.frame_count() != b.frame_count() || a.marker_count() != b.marker_count()) return false;
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    const double x = a.positions[i], y = b.positions[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return true;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("profile without --cutoff runs the default low-pass, records it and cuts the jitter") {
  const romface_test::FastEventFace actor = actor_at(120.0);
  const std::string take = write_take("actor120.trc", actor.face.take);
  const Run run = profile_of(take, "default120", "");
  const double raw = rest_jitter(actor, actor.face.take);
  const double cleaned = rest_jitter(actor, run.cleaned);
  std::vector<double> blinks = blink_peaks(actor, run.cleaned);
  std::printf("profile, default cleaning at 120 Hz: rest jitter %.4f mm -> %.4f mm (%.1fx cut); "
              "worst blink %.1f %% closed\n",
              raw, cleaned, raw / cleaned, 100.0 * *std::min_element(blinks.begin(), blinks.end()));
  // fast_events.cpp: 10 Hz order 4 cuts this jitter 12.6x; with no filter it is 1.0x.
  CHECK(raw / cleaned >= 10.0);
  for (double peak : blinks) CHECK(peak >= 0.90);
  const json& filter = run.profile["cleaning"]["filter"];
  CHECK(filter == json{{"type", "adaptive"}, {"order", 4}, {"cutoff_hz", 10.0}, {"zero_phase", true}});
  CHECK(run.profile["provenance"]["filter"]["choice"] == "default");
  CHECK(run.profile["provenance"]["filter"]["note"] ==
        "the default low-pass (10 Hz at rates of 40 Hz and above, none below)");
  CHECK(has(run.result.out, "low-pass (default; adaptive: Butterworth order 4, 10 Hz, 30 Hz in fast "
                            "events, zero-phase)"));

  // `clean --profile` reproduces the profile's cleaning exactly; `clean` without flags runs the
  // same default.
  const std::string again = tmp("again.trc");
  auto r = romface_test::run_process(cli() + " clean " + q(take) + " -o " + q(again) + " --profile " +
                                     q(tmp("default120.profile.json")));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(romface_test::read_text_file(again) ==
        romface_test::read_text_file(tmp("default120.clean/actor120.clean.trc")));
  r = romface_test::run_process(cli() + " clean " + q(take) + " -o " + q(again) + " --max-gap 10");
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "low-pass (default; adaptive: Butterworth order 4, 10 Hz"));
  CHECK(romface_test::read_text_file(again) ==
        romface_test::read_text_file(tmp("default120.clean/actor120.clean.trc")));
  // An explicit cutoff overrides the default, and is recorded as given.
  const Run given = profile_of(take, "given120", " --cutoff 6 --order 2");
  CHECK(given.profile["cleaning"]["filter"]["cutoff_hz"] == 6.0);
  CHECK(given.profile["cleaning"]["filter"]["order"] == 2);
  CHECK(given.profile["provenance"]["filter"] == json{{"choice", "given"}});
  // --order and --filter without --cutoff shape the default.
  const Run shaped = profile_of(take, "shaped120", " --order 2 --filter butterworth");
  CHECK(shaped.profile["cleaning"]["filter"] ==
        json{{"type", "butterworth"}, {"order", 2}, {"cutoff_hz", 10.0}, {"zero_phase", true}});
  CHECK(shaped.profile["provenance"]["filter"]["choice"] == "default");
}

TEST_CASE("profile with --cutoff 0 or --no-filter: exactly the unfiltered take and profile") {
  const romface_test::FastEventFace actor = actor_at(120.0);
  const std::string take = write_take("actor120.trc", actor.face.take);
  const Run zero = profile_of(take, "zero", " --cutoff 0");
  const Run none = profile_of(take, "none", " --no-filter");
  const Take raw = read_trc(take);
  for (const Run* run : {&zero, &none}) {
    CHECK(run->profile["cleaning"]["filter"].is_null());
    CHECK(run->profile["provenance"]["filter"] == json{{"choice", "off"}});
    CHECK(has(run->result.out, "  low-pass: off\n"));
    // The take has no gaps: unfiltered, the cleaned take is the take, sample for sample.
    CHECK(same_positions(run->cleaned, raw));
    CHECK(rest_jitter(actor, run->cleaned) == rest_jitter(actor, raw));
  }
  CHECK(zero.profile["markers"] == none.profile["markers"]);
  CHECK(zero.profile["cleaning"] == none.profile["cleaning"]);
  // The ranges are the raw take's extremes.
  const json& first = zero.profile["markers"][0];
  double low = 1e300;
  for (std::size_t f = 0; f < raw.frame_count(); ++f) low = std::min(low, raw.position(f, 0)[0]);
  CHECK(first["min"][0].get<double>() == low);
  // Off is off: no --order or --filter with it, and not both ways at once.
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {" --no-filter --cutoff 5", "--cutoff excludes --no-filter"},
           {" --cutoff 0 --order 2", "--order shapes the low-pass, and --cutoff 0 turns it off"},
           {" --no-filter --filter butterworth",
            "--filter shapes the low-pass, and --no-filter turns it off"}}) {
    const auto r = romface_test::run_process(cli() + " profile " + q(take) + " -o " +
                                             q(tmp("bad.profile.json")) + args);
    INFO(args << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(has(r.err, message));
  }
}

TEST_CASE("a take below 40 Hz gets no default low-pass, and the tools say so") {
  for (const double rate : {20.0, 30.0}) {
    const romface_test::FastEventFace actor = actor_at(rate);
    const std::string name = "actor" + std::to_string(int(rate));
    const std::string take = write_take(name + ".trc", actor.face.take);
    const Run run = profile_of(take, name, "");
    INFO(run.result.out);
    char note[256];
    std::snprintf(note, sizeof note,
                  "no low-pass: %g Hz is below 40 Hz, the lowest rate the default 10 Hz low-pass "
                  "runs at (--cutoff HZ, below half the rate, filters it anyway)",
                  rate);
    CHECK(has(run.result.out, std::string("  low-pass: off (") + note + ")\n"));
    CHECK(run.profile["cleaning"]["filter"].is_null());
    CHECK(run.profile["provenance"]["filter"] == json{{"choice", "default"}, {"note", note}});
    CHECK(same_positions(run.cleaned, read_trc(take)));
    // An explicit cutoff below Nyquist still filters it.
    const Run given = profile_of(take, name + "given", " --cutoff 5");
    CHECK(given.profile["cleaning"]["filter"]["cutoff_hz"] == 5.0);
    CHECK(rest_jitter(actor, given.cleaned) < rest_jitter(actor, actor.face.take));
  }
  // 40 Hz is the lowest rate it runs at.
  const romface_test::FastEventFace actor = actor_at(40.0);
  const Run at40 = profile_of(write_take("actor40.trc", actor.face.take), "actor40", "");
  CHECK(at40.profile["cleaning"]["filter"]["cutoff_hz"] == 10.0);
  CHECK(rest_jitter(actor, at40.cleaned) < rest_jitter(actor, actor.face.take));
}

TEST_CASE("profile: takes on both sides of 40 Hz cannot share the default low-pass") {
  const std::string fast = write_take("mixed60.trc", actor_at(60.0).face.take);
  const std::string slow = write_take("mixed30.trc", actor_at(30.0).face.take);
  const std::string out = tmp("mixed.profile.json");
  auto r = romface_test::run_process(cli() + " profile " + q(fast) + " " + q(slow) + " -o " + q(out));
  CHECK(r.exit_code == 1);
  CHECK(has(r.err, slow + ": 30 Hz is below 40 Hz, where the default 10 Hz low-pass does not run, "
                          "but " + fast + " (60 Hz) gets it: one profile has one low-pass for all "
                          "its takes; give --cutoff HZ (below half the lowest rate) or --no-filter"));
  CHECK_FALSE(std::filesystem::exists(out));
  r = romface_test::run_process(cli() + " profile " + q(fast) + " " + q(slow) + " -o " + q(out) +
                                " --cutoff 8 -q");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(read_json(out)["cleaning"]["filter"]["cutoff_hz"] == 8.0);
}
