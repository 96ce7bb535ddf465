// Issue 25's round trip through the bundled MakeHuman head (tests/support/roundtrip.h): virtual
// markers on the head's own skin under a known 20 s performance, a profile from a ROM take of
// them, the performance solved back with the bundled mapping. Prints, per method given (default
// rom), every driven channel's and bone's error (% of its range: RMS, p99, correlation with the
// truth), the all-bone figures and the face's skin error (mm), then issue 25's quoted figures.
//   build/bench/bench_roundtrip [METHOD ...] [--seconds S] [--noise MM] [--seed N] [--no-stabilise]
//   [--stable A,B,C] (stable markers instead of the profile's) [--vertex] (markers on the nearest
//   vertex, not the nearest skin point)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "roundtrip.h"

namespace {

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> names;
  size_t start = 0;
  for (size_t comma; (comma = list.find(',', start)) != std::string::npos; start = comma + 1)
    names.push_back(list.substr(start, comma - start));
  names.push_back(list.substr(start));
  return names;
}

// The robustness check of the round-trip test: the performance solved clean and with a fault in
// its cleaned take (a 20 mm ghost on one marker, or it missing, or two markers swapped, 30 frames
// from frame `at`); per bone, the largest move of any of its channels from the clean solve, % of
// the channel's range; with `trace`, that bone's channels frame by frame over the fault.
struct Fault {
  std::string ghost, swap, trace;
  bool missing = false;
  long at = -1;  // default: frame 600 (ghost), 300 (swap), the tests' frames
};

void print_trace(const romface_roundtrip::RoundTripResult& clean,
                 const romface_roundtrip::RoundTripResult& bad, size_t first, size_t end,
                 size_t from) {
  const size_t n = clean.specs.size();
  std::printf("      frame: per channel truth / clean / faulty, %% of range\n");
  for (size_t f = from; f < from + 45 && f < clean.frames; ++f) {
    std::printf("      %5zu", f);
    for (size_t c = first; c < end; ++c) {
      const double range = clean.specs[c].max - clean.specs[c].min;
      std::printf("  %7.2f %7.2f %7.2f", 100 * clean.truth[f * n + c] / range,
                  100 * clean.solved[f * n + c] / range, 100 * bad.solved[f * n + c] / range);
    }
    std::printf("\n");
  }
}

int print_moves(romface_roundtrip::RoundTripOptions options, const Fault& fault) {
  const std::vector<std::string> pair = split(fault.swap);
  if (!fault.swap.empty() && pair.size() != 2) {
    std::fprintf(stderr, "bench_roundtrip: --swap A,B\n");
    return 2;
  }
  const size_t at = size_t(fault.at >= 0 ? fault.at : (fault.swap.empty() ? 600 : 300));
  const romface_roundtrip::RoundTripResult clean = romface_roundtrip::run_round_trip(options);
  options.corrupt_cleaned = [&](romface::tools::Take& take) {
    if (!fault.ghost.empty() && fault.missing)
      romface_roundtrip::offset_marker(take, fault.ghost, {NAN, NAN, NAN}, at, 30);
    else if (!fault.ghost.empty())
      romface_roundtrip::offset_marker(take, fault.ghost, {0.0, 20.0, 0.0}, at, 30);
    if (!fault.swap.empty()) romface_roundtrip::swap_markers(take, pair[0], pair[1], at, 30);
  };
  const romface_roundtrip::RoundTripResult bad = romface_roundtrip::run_round_trip(options);
  const std::string what = fault.ghost.empty()
                               ? "swap " + fault.swap
                               : (fault.missing ? "missing " : "20 mm ghost on ") + fault.ghost;
  std::printf("  %s from frame %zu: largest move from the clean solve (%% of range)\n",
              what.c_str(), at);
  const size_t n = clean.specs.size();
  double worst = 0.0;
  std::string worst_bone;
  for (size_t s = 0; s < n;) {
    const std::string& bone = clean.specs[s].bone;
    const size_t first = s;
    double most = 0.0;
    for (; s < n && clean.specs[s].bone == bone; ++s)
      for (size_t f = 0; f < clean.frames; ++f)
        most = std::max(most, std::fabs(clean.solved[f * n + s] - bad.solved[f * n + s]) /
                                  (clean.specs[s].max - clean.specs[s].min));
    std::printf("    %-18s %6.2f\n", bone.c_str(), 100.0 * most);
    if (bone == fault.trace) print_trace(clean, bad, first, s, at >= 5 ? at - 5 : 0);
    if (most > worst) worst = most, worst_bone = bone;
  }
  std::printf("  largest: %.2f %% (%s)\n", 100.0 * worst, worst_bone.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  romface_roundtrip::RoundTripOptions options;
  options.sample_data_dir = ROMFACE_SAMPLE_DATA_DIR;
  std::vector<std::string> methods;
  nlohmann::json solve_settings;  // --solve '{"prior": 0.01}': the mapping's "solve" block
  Fault fault;  // --ghost MARKER [--missing] | --swap A,B [--at FRAME] [--trace BONE]
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seconds" && i + 1 < argc) options.performance_seconds = std::atof(argv[++i]);
    else if (arg == "--noise" && i + 1 < argc) options.noise_mm = std::atof(argv[++i]);
    else if (arg == "--seed" && i + 1 < argc) options.seed = uint32_t(std::atol(argv[++i]));
    else if (arg == "--no-stabilise") options.stabilise = false;
    else if (arg == "--vertex") options.attach_to_vertex = true;
    else if (arg == "--attachments") options.edit_mapping = romface_roundtrip::add_skin_attachments;
    else if (arg == "--solve" && i + 1 < argc) solve_settings = nlohmann::json::parse(argv[++i]);
    else if (arg == "--stable" && i + 1 < argc) options.stable_markers = split(argv[++i]);
    else if (arg == "--ghost" && i + 1 < argc) fault.ghost = argv[++i];
    else if (arg == "--swap" && i + 1 < argc) fault.swap = argv[++i];
    else if (arg == "--missing") fault.missing = true;
    else if (arg == "--at" && i + 1 < argc) fault.at = std::atol(argv[++i]);
    else if (arg == "--trace" && i + 1 < argc) fault.trace = argv[++i];
    else if (!arg.empty() && arg[0] != '-') methods.push_back(arg);
    else {
      std::fprintf(stderr,
                   "usage: %s [METHOD ...] [--seconds S] [--noise MM] [--seed N] "
                   "[--no-stabilise] [--stable A,B,C] [--vertex] [--attachments] [--solve JSON] "
                   "[--ghost MARKER [--missing] | --swap A,B] [--at FRAME] [--trace BONE]\n",
                   argv[0]);
      return 2;
    }
  }
  if (methods.empty()) methods.push_back("rom");
  if (!solve_settings.is_null()) {
    const auto attach = options.edit_mapping;
    options.edit_mapping = [attach, solve_settings](nlohmann::json& mapping,
                                                    const romface_roundtrip::RoundTripScene& scene) {
      if (attach) attach(mapping, scene);
      mapping["solve"] = solve_settings;
    };
  }
  std::printf(
      "round trip: MakeHuman head, %g s performance at %g Hz, noise %g mm, seed %u, "
      "stabilisation %s%s, markers on the nearest %s\n",
      options.performance_seconds, options.rate_hz, options.noise_mm, options.seed,
      options.stabilise ? "on" : "off",
      options.stable_markers.empty() || !options.stabilise ? "" : " (given markers)",
      options.attach_to_vertex ? "vertex" : "skin point");
  for (const std::string& name : methods) {
    options.method = romface_method_from_name(name.c_str());
    if (options.method == ROMFACE_METHOD_COUNT_) {
      std::fprintf(stderr, "bench_roundtrip: unknown method \"%s\"\n", name.c_str());
      return 2;
    }
    try {
      if (!fault.ghost.empty() || !fault.swap.empty()) {
        std::printf("method %s\n", name.c_str());
        if (const int failed = print_moves(options, fault)) return failed;
        continue;
      }
      const auto start = std::chrono::steady_clock::now();
      const romface_roundtrip::RoundTripResult result = romface_roundtrip::run_round_trip(options);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf("%s", romface_roundtrip::format_result(result, name).c_str());
      std::printf(
          "  checks: LBS at rest %.2g m, LBS vs SkeletonPoser %.2g m, ROM reach %.4f, "
          "profile rest %.3f mm, contact shortfall %zu frames, registration %.2f mm RMS\n",
          result.rest_lbs_error_m, result.lbs_vs_poser_error_m, result.rom_reach_min,
          result.profile_rest_error_mm, result.performance_contact_shortfall,
          result.scene.fit_rms_m * 1e3);
      std::printf("  romface_solve: %.2f us per frame, %.2f cost evaluations per frame\n",
                  result.solve_us_per_frame, result.fit_evaluations_per_frame);
      std::printf("  stable markers' largest motion:");
      for (const auto& [marker, mm] : result.stable_motion_mm)
        std::printf(" %s %.3f mm", marker.c_str(), mm);
      std::printf(
          "\n  markers on the skin (distance from the registered marker; strongest weights):\n");
      for (const romface_roundtrip::SkinAttachment& a : result.scene.attachments) {
        std::printf("    %-18s %5.2f mm ", a.marker.c_str(), a.distance * 1e3);
        for (size_t k = 0; k < a.bones.size() && k < 3; ++k)
          std::printf(" %s %.2f", a.bones[k].c_str(), a.weights[k]);
        std::printf("\n");
      }
      std::printf("  (%.2f s)\n", seconds);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_roundtrip: %s\n", e.what());
      return 1;
    }
  }
  std::printf(
      "issue 25 quotes: rom: skin 0.32 mm RMS, 1.06 mm p99 (face motion 2.0 mm RMS), bones 7.3 %% "
      "RMS / 30.4 %% p99, lips' sides 10-15 %% RMS with correlation 0.3-0.6 (oris07 15 %%, "
      "levator05 16 %%); solve: skin 0.083 mm RMS / 0.22 mm p99, bones 3.9 %% / 14.7 %%\n");
  return 0;
}
