// Issue 10, "measure first", at the bone level: the fast events of fast_events.cpp through the
// runtime solve. The actor's takes (fast_events_actor.h) are cleaned with the default settings,
// a profile is built from a ROM-style take of the actor (the same script without head motion,
// other jitter), and a small skeleton is solved through the public C API:
//   head (root) -> lid_l, lid_r, lip_upper (position, local limits)
//   head -> jaw (rotation about +x, driven by the chin's -y) -> lip_lower (position)
// with a contact constraint keeping lip_upper above lip_lower + gap along +y. Each positional
// bone's limits are its marker's profile range in metres, so a bone follows its marker 1:1.
// The "true" bone trajectory is the solve of the noise-free truth markers (raw frames: the
// runtime stabilises and removes the jaw, no cleaning) with the same rig.
// Metrics (all in model space, metres or degrees): a bone's range is the length of its limit
// box's diagonal (the jaw: max_deg - min_deg); an error is the distance between two bone
// positions (the jaw: the angle between two rotations) divided by that range.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clean.h"
#include "fast_events_actor.h"
#include "romface/romface.h"
#include "synthetic_face.h"

using romface::tools::CleanReport;
using romface::tools::CleanSettings;
using romface::tools::FilterType;
using romface::tools::JawMethod;
using romface::tools::Take;
using romface_test::FastEvent;
using romface_test::FastEventFace;
using romface_test::FastEventKind;
using romface_test::frame_at;
using romface_test::Vec3;
using json = nlohmann::json;

namespace {

const char* const kPrefix = "FaceRobot_";
constexpr double kMetresPerMm = 0.001;

enum Bone { head, lid_l, lid_r, lip_upper, jaw, lip_lower, bone_count };
const char* const kBoneNames[bone_count] = {"head", "lid_l", "lid_r", "lip_upper", "jaw", "lip_lower"};
const int32_t kParents[bone_count] = {-1, head, head, head, head, jaw};
// The marker driving each bone (none for the head).
const char* const kDriver[bone_count] = {nullptr, "LEyelidUpper", "REyelidUpper", "LipUpper", "Chin",
                                         "LipLower"};
constexpr double kJawMinDeg = -1.0, kJawMaxDeg = 20.0;

std::string marker(const char* name) { return std::string(kPrefix) + name; }

CleanSettings settings_for(FilterType filter, JawMethod jaw_method, double rate_hz) {
  CleanSettings s = romface_test::default_cleaning();
  s.filter = filter;
  for (const char* m : {"LEar", "REar", "RBHD", "LBHD", "LForehead", "RForehead", "NoseBridge", "NoseTip"})
    s.stable.push_back(marker(m));
  for (const char* m : {"Chin", "LJawEnd", "RJawEnd"}) s.jaw.push_back(marker(m));
  for (const char* m : {"LipLower", "LLipLowerBend", "RLipLowerBend"}) s.lower_lip.push_back(marker(m));
  s.jaw_method = jaw_method;
  s.rest = romface::tools::RestChoice{std::size_t(0.25 * rate_hz), std::size_t(1.35 * rate_hz)};
  return s;
}

// The profile of the ROM take, built as `romface profile` does (clean_signal, preparation
// references from the take, prepare_take, build_profile).
json rom_profile(const FastEventFace& rom, const CleanSettings& settings) {
  Take take = rom.face.take;
  CleanReport report;
  std::string error;
  json preparation;
  bool ok = romface::tools::clean_signal(take, settings, report, error) &&
            romface::tools::preparation_profile(take, settings, preparation, error) &&
            romface::tools::prepare_take(take, preparation, report, error);
  INFO(error);
  REQUIRE(ok);
  nlohmann::ordered_json profile;
  ok = romface::tools::build_profile({&take}, {"rom.trc"}, settings, preparation,
                                     romface::tools::RangeChoice{}, profile, error);
  INFO(error);
  REQUIRE(ok);
  return json(profile);
}

const json& profile_marker(const json& profile, const char* name) {
  for (const json& m : profile["markers"])
    if (m["name"] == marker(name)) return m;
  FAIL("no marker " << name);
  static const json none;
  return none;
}

Vec3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// The skeleton: bones at their markers' profile rest (the prepared capture space is the head
// frame of the ROM take, in mm), the jaw at the middle of the jaw ends (its hinge).
struct Skeleton {
  std::array<romface_transform, bone_count> rest{};
  std::array<Vec3, bone_count> model_rest{};

  explicit Skeleton(const json& profile) {
    auto rest_of = [&](const char* name) {
      return romface_test::scale(vec(profile_marker(profile, name)["rest"]), kMetresPerMm);
    };
    model_rest[head] = {0, 0, 0};
    for (int b = lid_l; b < bone_count; ++b) model_rest[b] = rest_of(kDriver[b]);
    model_rest[jaw] = romface_test::scale(romface_test::add(rest_of("LJawEnd"), rest_of("RJawEnd")), 0.5);
    for (int b = 0; b < bone_count; ++b) {
      const Vec3 parent = kParents[b] < 0 ? Vec3{0, 0, 0} : model_rest[std::size_t(kParents[b])];
      const Vec3 local = romface_test::sub(model_rest[b], parent);
      rest[b] = romface_transform{{float(local[0]), float(local[1]), float(local[2])}, {0, 0, 0, 1}, {1, 1, 1}};
    }
  }
  romface_skeleton_desc desc() const {
    return romface_skeleton_desc{bone_count, kBoneNames, kParents, rest.data()};
  }
};

// The bones' local limits: each marker's profile range around its rest, in metres.
struct Limits {
  std::array<Vec3, bone_count> min{}, max{};
  std::array<double, bone_count> range{};
};

Limits limits_of(const json& profile) {
  Limits l;
  for (int b = lid_l; b < bone_count; ++b) {
    const json& m = profile_marker(profile, kDriver[b]);
    const Vec3 rest = vec(m["rest"]);
    l.min[b] = romface_test::scale(romface_test::sub(vec(m["min"]), rest), kMetresPerMm);
    l.max[b] = romface_test::scale(romface_test::sub(vec(m["max"]), rest), kMetresPerMm);
    l.range[b] = romface_test::distance(l.min[b], l.max[b]);
  }
  l.range[jaw] = kJawMaxDeg - kJawMinDeg;
  return l;
}

// The contact's gap: the lips' rest separation along +y less 1 mm (as the bundled mapping).
double contact_gap(const Skeleton& skeleton) {
  return skeleton.model_rest[lip_upper][1] - skeleton.model_rest[lip_lower][1] - 0.001;
}

std::string mapping_text(const Limits& limits, double gap, bool contact) {
  json bones = json::array();
  for (int b = lid_l; b < bone_count; ++b) {
    if (b == jaw) {
      bones.push_back({{"bone", kBoneNames[b]}, {"drive", "rotation"}, {"marker", marker(kDriver[b])},
                       {"rotation", json::array({{{"axis", "x"}, {"driver", "-y"},
                                                  {"min_deg", kJawMinDeg}, {"max_deg", kJawMaxDeg}}})}});
      continue;
    }
    const Vec3 lo = limits.min[b], hi = limits.max[b];
    bones.push_back({{"bone", kBoneNames[b]}, {"marker", marker(kDriver[b])},
                     {"limits", {{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}}}});
  }
  json mapping = {{"format", "romface.mapping"}, {"version", 1}, {"method", "rom"},
                  {"capture_to_model", {{"axes", {"x", "y", "z"}}, {"scale", kMetresPerMm}}},
                  {"limits_space", "local"}, {"bones", bones}, {"constraints", json::array()}};
  if (contact)
    mapping["constraints"].push_back(
        {{"type", "contact"}, {"upper", "lip_upper"}, {"lower", "lip_lower"}, {"axis", "+y"}, {"gap", gap}});
  return mapping.dump();
}

// A rig and its solver, from a profile and a mapping in memory.
struct Solve {
  romface_profile* profile = nullptr;
  romface_mapping* mapping = nullptr;
  romface_rig* rig = nullptr;
  romface_solver* solver = nullptr;

  Solve(const json& profile_json, const std::string& mapping_json, const Skeleton& skeleton) {
    romface_error error{};
    const std::string profile_text = profile_json.dump();
    REQUIRE(romface_profile_load_memory(profile_text.data(), profile_text.size(), nullptr, &profile,
                                        &error) == ROMFACE_OK);
    INFO(error.message);
    REQUIRE(romface_mapping_load_memory(mapping_json.data(), mapping_json.size(), nullptr, &mapping,
                                        &error) == ROMFACE_OK);
    const romface_skeleton_desc desc = skeleton.desc();
    const romface_result bound = romface_rig_create(profile, mapping, &desc, nullptr, &rig, &error);
    INFO(error.message);
    REQUIRE(bound == ROMFACE_OK);
    REQUIRE(romface_solver_create(rig, nullptr, &solver, &error) == ROMFACE_OK);
  }
  ~Solve() {
    romface_solver_destroy(solver);
    romface_rig_destroy(rig);
    romface_mapping_destroy(mapping);
    romface_profile_destroy(profile);
  }
  Solve(const Solve&) = delete;
  Solve& operator=(const Solve&) = delete;

  // Every frame of `take` (markers matched by name), poses per frame in skeleton order.
  std::vector<std::array<romface_transform, bone_count>> run(const Take& take, uint32_t flags) {
    romface_solver_reset(solver);
    const std::size_t count = romface_rig_marker_count(rig);
    std::vector<std::size_t> source(count);
    for (std::size_t i = 0; i < count; ++i) {
      const auto found = take.find_marker(romface_rig_marker_name(rig, i));
      REQUIRE(found);
      source[i] = *found;
    }
    std::vector<float> markers(count * 3);
    std::vector<std::array<romface_transform, bone_count>> poses(take.frame_count());
    bool solved = true;
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      for (std::size_t i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k) markers[i * 3 + std::size_t(k)] = float(take.position(f, source[i])[k]);
      const romface_frame frame{markers.data(), count, take.times[f], flags};
      solved = solved && romface_solve(solver, &frame, poses[f].data(), bone_count) == ROMFACE_OK;
    }
    REQUIRE(solved);
    return poses;
  }
};

using Poses = std::vector<std::array<romface_transform, bone_count>>;

Vec3 translation(const romface_transform& t) { return {t.translation[0], t.translation[1], t.translation[2]}; }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// v turned by the unit quaternion q (x, y, z, w).
Vec3 rotate(const float q[4], const Vec3& v) {
  const Vec3 u{q[0], q[1], q[2]};
  const double w = q[3];
  const Vec3 uv = cross(u, v), uuv = cross(u, uv);
  return romface_test::add(v, romface_test::add(romface_test::scale(uv, 2 * w), romface_test::scale(uuv, 2.0)));
}

double angle_degrees(const float a[4], const float b[4]) {
  double dot = 0.0;
  for (int k = 0; k < 4; ++k) dot += double(a[k]) * double(b[k]);
  return 2.0 * std::acos(std::min(1.0, std::fabs(dot))) * 180.0 / 3.14159265358979323846;
}

// The lips' separation along +y in model space (the head root is not driven: at rest, at 0).
double lip_separation(const std::array<romface_transform, bone_count>& pose) {
  const Vec3 lower = romface_test::add(translation(pose[jaw]), rotate(pose[jaw].rotation, translation(pose[lip_lower])));
  return translation(pose[lip_upper])[1] - lower[1];
}

// Bone b's error between two solves of a frame, as a fraction of its range.
double bone_error(const Poses& a, const Poses& b, std::size_t f, int bone, const Limits& limits) {
  if (bone == jaw) return angle_degrees(a[f][jaw].rotation, b[f][jaw].rotation) / limits.range[jaw];
  return romface_test::distance(translation(a[f][std::size_t(bone)]), translation(b[f][std::size_t(bone)])) /
         limits.range[std::size_t(bone)];
}

struct Accuracy {
  double rms = 0.0, p99 = 0.0, rest = 0.0;
};

Accuracy accuracy_of(std::vector<double> errors, const std::vector<double>& rest_errors) {
  Accuracy a;
  double sum = 0.0, rest_sum = 0.0;
  for (double e : errors) sum += e * e;
  for (double e : rest_errors) rest_sum += e * e;
  a.rms = std::sqrt(sum / double(errors.size()));
  a.rest = std::sqrt(rest_sum / double(rest_errors.size()));
  std::sort(errors.begin(), errors.end());
  a.p99 = errors[std::size_t(std::ceil(0.99 * double(errors.size()))) - 1];
  return a;
}

const int kMeasured[] = {lid_l, lid_r, lip_upper, jaw, lip_lower};

struct BoneFigures {
  std::vector<double> blink_peak;    // per full blink, the lower of the two lid bones: fraction of
                                     // the closed (-y) limit
  std::vector<double> lip_gap;       // per closure, the widest (separation - gap) over the middle
                                     // half of its hold, metres
  std::size_t crossings = 0;         // frames with the upper lip below the lower lip + gap
  double lip_motion = 0.0;           // jaw-only segment: the lower lip bone's widest offset from
                                     // its rest (relative to the jaw), fraction of its range
  double jaw_leak = 0.0;             // ... its widest distance from the actor's true lip-only
                                     // motion: the jaw motion left in it
  std::array<Accuracy, bone_count> bones{};
  Accuracy overall;

  double worst_blink() const { return *std::min_element(blink_peak.begin(), blink_peak.end()); }
  double worst_gap() const { return *std::max_element(lip_gap.begin(), lip_gap.end()); }
};

std::size_t crossings_of(const Poses& poses, double gap) {
  std::size_t n = 0;
  for (const auto& pose : poses) n += lip_separation(pose) < gap - 1e-6 ? 1 : 0;
  return n;
}

BoneFigures measure(const FastEventFace& actor, const Take& take, const Poses& solved, const Poses& truth,
                    const Skeleton& skeleton, const Limits& limits, double gap) {
  BoneFigures out;
  for (const FastEvent& e : actor.events) {
    if (e.kind == FastEventKind::blink) {
      if (e.closure < 0.95) continue;
      double worst = 1e9;
      for (int lid : {lid_l, lid_r}) {
        double peak = -1e9;
        const double rest_y = double(skeleton.rest[std::size_t(lid)].translation[1]);
        for (std::size_t f = frame_at(take, e.start_s - 0.05); f <= frame_at(take, e.end_s + 0.05); ++f)
          peak = std::max(peak, (rest_y - double(solved[f][std::size_t(lid)].translation[1])) / -limits.min[std::size_t(lid)][1]);
        worst = std::min(worst, peak);
      }
      out.blink_peak.push_back(worst);
    } else {
      const double centre = 0.5 * (e.hold_start_s + e.hold_end_s);
      const double quarter = 0.25 * (e.hold_end_s - e.hold_start_s);
      double widest = -1e9;
      for (std::size_t f = frame_at(take, centre - quarter); f <= frame_at(take, centre + quarter); ++f)
        widest = std::max(widest, lip_separation(solved[f]) - gap);
      out.lip_gap.push_back(widest);
    }
  }
  out.crossings = crossings_of(solved, gap);
  // The jaw-only segment (8.8-9.8 s: the lower lip rides the jaw rigidly). With the jaw removed
  // perfectly the lower lip bone (limits = its marker's range: 1:1 in metres) stays at rest: its
  // lip-only motion (the generator's jaw_local) is its rest there.
  const Vec3 lip_rest = translation(skeleton.rest[lip_lower]);
  const std::size_t lip_marker = actor.face.index("LipLower");
  for (std::size_t f = frame_at(take, 8.8); f <= frame_at(take, 9.8); ++f) {
    const Vec3 bone = translation(solved[f][lip_lower]);
    const Vec3 lip_only = romface_test::sub(actor.face.jaw_local[f * actor.face.markers + lip_marker],
                                            actor.rest_local(lip_marker));
    const Vec3 ideal = romface_test::add(lip_rest, romface_test::scale(lip_only, kMetresPerMm));
    out.lip_motion = std::max(out.lip_motion, romface_test::distance(bone, lip_rest) / limits.range[lip_lower]);
    out.jaw_leak = std::max(out.jaw_leak, romface_test::distance(bone, ideal) / limits.range[lip_lower]);
  }
  // The truth is at rest in the two rest segments (head motion only).
  std::vector<bool> at_rest(take.frame_count(), false);
  for (std::size_t f = frame_at(take, 0.25); f <= frame_at(take, 1.35); ++f) at_rest[f] = true;
  for (std::size_t f = frame_at(take, 12.1); f <= frame_at(take, 13.4); ++f) at_rest[f] = true;
  std::vector<double> all, all_rest;
  for (int bone : kMeasured) {
    std::vector<double> errors, rest_errors;
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      const double e = bone_error(solved, truth, f, bone, limits);
      errors.push_back(e);
      if (at_rest[f]) rest_errors.push_back(e);
    }
    all.insert(all.end(), errors.begin(), errors.end());
    all_rest.insert(all_rest.end(), rest_errors.begin(), rest_errors.end());
    out.bones[std::size_t(bone)] = accuracy_of(errors, rest_errors);
  }
  out.overall = accuracy_of(all, all_rest);
  return out;
}

Take cleaned(const FastEventFace& actor, const CleanSettings& settings, const json& profile) {
  Take take = romface_test::recorded_with_gaps(actor);
  CleanReport report;
  std::string error;
  const bool ok = romface::tools::clean_take(take, settings, &profile, report, error);
  INFO(error);
  REQUIRE(ok);
  return take;
}

void print_events(const char* name, const BoneFigures& f, std::size_t crossings_unconstrained) {
  std::printf("  %-12s blink bone peak min %5.1f %% (", name, 100.0 * f.worst_blink());
  for (double b : f.blink_peak) std::printf(" %.0f", 100.0 * b);
  std::printf(" )  lip bones sep-gap at closures max %.2f mm (", 1000.0 * f.worst_gap());
  for (double g : f.lip_gap) std::printf(" %.2f", 1000.0 * g);
  std::printf(" )  crossings %zu (no constraint %zu)\n", f.crossings, crossings_unconstrained);
}

void print_accuracy(const BoneFigures& before, const BoneFigures& after, const Limits& limits) {
  std::printf("  %-10s  %-12s  %-26s  %-26s\n", "bone", "range", "butterworth rms/p99/rest %",
              "adaptive rms/p99/rest %");
  auto row = [](const char* name, const char* range, const Accuracy& b, const Accuracy& a) {
    std::printf("  %-10s  %-12s  %6.2f %6.2f %6.2f       %6.2f %6.2f %6.2f\n", name, range, 100 * b.rms,
                100 * b.p99, 100 * b.rest, 100 * a.rms, 100 * a.p99, 100 * a.rest);
  };
  for (int bone : kMeasured) {
    char range[32];
    std::snprintf(range, sizeof range, bone == jaw ? "%.1f deg" : "%.2f mm",
                  bone == jaw ? limits.range[jaw] : 1000 * limits.range[std::size_t(bone)]);
    row(kBoneNames[bone], range, before.bones[std::size_t(bone)], after.bones[std::size_t(bone)]);
  }
  row("overall", "", before.overall, after.overall);
}

}  // namespace

TEST_CASE("fast events through the runtime solve: lid bones close, lip bones meet and never cross") {
  const double rate = GENERATE(120.0, 60.0);
  romface_test::FastEventOptions options;
  options.rate_hz = rate;
  const FastEventFace actor = romface_test::make_fast_event_face(options);
  romface_test::FastEventOptions rom_options = options;
  rom_options.head_motion = false;  // a ROM session: the actor faces the cameras
  rom_options.seed = 2;
  const FastEventFace rom = romface_test::make_fast_event_face(rom_options);

  for (const JawMethod method : {JawMethod::rigid, JawMethod::thesis}) {
    const char* method_name = romface::tools::jaw_method_name(method);
    INFO("jaw method " << method_name << ", " << rate << " Hz");
    const auto settings_for = [rate](FilterType filter, JawMethod jaw) {
      return ::settings_for(filter, jaw, rate);
    };
    const json profile = rom_profile(rom, settings_for(FilterType::adaptive, method));
    REQUIRE(profile["hierarchy"]["method"] == method_name);
    const Skeleton skeleton(profile);
    const Limits limits = limits_of(profile);
    const double gap = contact_gap(skeleton);
    Solve constrained(profile, mapping_text(limits, gap, true), skeleton);
    Solve unconstrained(profile, mapping_text(limits, gap, false), skeleton);

    // Raw truth frames: the runtime stabilises and removes the jaw itself (no cleaning).
    const Poses truth = constrained.run(actor.truth, ROMFACE_FRAME_RAW);
    const Take adaptive_take = cleaned(actor, settings_for(FilterType::adaptive, method), profile);
    const Take butterworth_take = cleaned(actor, settings_for(FilterType::butterworth, method), profile);
    const Poses adaptive = constrained.run(adaptive_take, ROMFACE_FRAME_CLEANED);
    const Poses butterworth = constrained.run(butterworth_take, ROMFACE_FRAME_CLEANED);
    const std::size_t crossings_adaptive = crossings_of(unconstrained.run(adaptive_take, ROMFACE_FRAME_CLEANED), gap);
    const std::size_t crossings_butterworth =
        crossings_of(unconstrained.run(butterworth_take, ROMFACE_FRAME_CLEANED), gap);
    const std::size_t crossings_truth = crossings_of(unconstrained.run(actor.truth, ROMFACE_FRAME_RAW), gap);

    const BoneFigures after = measure(actor, adaptive_take, adaptive, truth, skeleton, limits, gap);
    const BoneFigures before = measure(actor, butterworth_take, butterworth, truth, skeleton, limits, gap);
    const BoneFigures ideal = measure(actor, actor.truth, truth, truth, skeleton, limits, gap);
    std::printf("fast events, bones (%g Hz, jaw removal %s, contact gap %.2f mm)\n", rate, method_name, 1000 * gap);
    print_events("truth", ideal, crossings_truth);
    print_events("butterworth", before, crossings_butterworth);
    print_events("adaptive", after, crossings_adaptive);
    std::printf("  jaw-only segment, lower lip bone off its rest (relative to the jaw): truth %.1f %%, "
                "butterworth %.1f %%, adaptive %.1f %%; jaw leak (off the true lip-only motion): truth "
                "%.1f %%, butterworth %.1f %%, adaptive %.1f %%\n",
                100 * ideal.lip_motion, 100 * before.lip_motion, 100 * after.lip_motion,
                100 * ideal.jaw_leak, 100 * before.jaw_leak, 100 * after.jaw_leak);
    print_accuracy(before, after, limits);

    // The contact holds in every frame of every solve.
    CHECK(ideal.crossings == 0);
    CHECK(before.crossings == 0);
    CHECK(after.crossings == 0);
    CHECK(crossings_adaptive > 0);  // without it the lips do cross: the constraint is exercised
    // Both jaw methods leave <= 5 % of the lower lip's range of jaw motion in its bone.
    CHECK(after.jaw_leak <= 0.05);
    CHECK(before.jaw_leak <= 0.05);
    // The event-preserving default is no less accurate than the Butterworth it replaced: overall
    // RMS and p99, and every bone's RMS, within 2 % of their value; rest error within 0.1 % of
    // the range. A bone's p99 may lose up to 0.5 % of its range (at 60 Hz the lower lip's p99 is
    // 3.0 % against 2.8 %: the adaptive filter follows the fast jaw more, jitter included).
    const auto no_worse = [](const char* name, const Accuracy& a, const Accuracy& o, bool overall) {
      INFO("bone " << name);
      CHECK(a.rms <= 1.02 * o.rms);
      CHECK(a.p99 <= (overall ? 1.02 * o.p99 : o.p99 + 0.005));
      CHECK(a.rest <= o.rest + 0.001);
    };
    for (int bone : kMeasured)
      no_worse(kBoneNames[bone], after.bones[std::size_t(bone)], before.bones[std::size_t(bone)], false);
    no_worse("overall", after.overall, before.overall, true);
    for (std::size_t i = 0; i < after.blink_peak.size(); ++i) {
      INFO("blink " << i);
      CHECK(after.blink_peak[i] >= 0.90);
    }
    for (std::size_t i = 0; i < after.lip_gap.size(); ++i) {
      INFO("lip closure " << i);
      CHECK(after.lip_gap[i] <= 0.001);
    }
  }
}

namespace {

// The rig above on a head bone turned 20 degrees about x at rest (a head bone that follows the
// neck): every bone's local rest is its model rest in the head's axes, the limits stay the
// markers' ranges in those axes. Model positions of the lips, metres.
struct TiltedLips {
  romface_test::Mat3 head;
  Skeleton skeleton;

  TiltedLips(const json& profile, double tilt_deg)
      : head(romface_test::axis_angle({1, 0, 0}, tilt_deg * 3.14159265358979323846 / 180.0)),
        skeleton(profile) {
    const double half = 0.5 * tilt_deg * 3.14159265358979323846 / 180.0;
    skeleton.rest[head_bone()].rotation[0] = float(std::sin(half));
    skeleton.rest[head_bone()].rotation[3] = float(std::cos(half));
    for (int b = lid_l; b < bone_count; ++b) {
      const Vec3 parent = skeleton.model_rest[std::size_t(kParents[b])];
      const Vec3 local = transpose_times(head, romface_test::sub(skeleton.model_rest[std::size_t(b)], parent));
      for (int k = 0; k < 3; ++k) skeleton.rest[std::size_t(b)].translation[k] = float(local[std::size_t(k)]);
    }
  }
  static std::size_t head_bone() { return std::size_t(Bone::head); }
  static Vec3 transpose_times(const romface_test::Mat3& m, const Vec3& v) {
    return {m.m[0][0] * v[0] + m.m[1][0] * v[1] + m.m[2][0] * v[2],
            m.m[0][1] * v[0] + m.m[1][1] * v[1] + m.m[2][1] * v[2],
            m.m[0][2] * v[0] + m.m[1][2] * v[1] + m.m[2][2] * v[2]};
  }
  // Upper lip minus lower lip along model +y.
  double separation(const std::array<romface_transform, bone_count>& pose) const {
    const Vec3 upper = head * translation(pose[lip_upper]);
    const Vec3 lower_in_head =
        romface_test::add(translation(pose[jaw]), rotate(pose[jaw].rotation, translation(pose[lip_lower])));
    return upper[1] - (head * lower_in_head)[1];
  }
};

// The truth take with the lips pressed during every B/P/M closure's hold, harder than the ROM
// take ever did: the upper lip marker 3 mm down and 2 mm back, the lower one 3 mm up and 2 mm
// forward (head frame), beyond their ranges. Returns the pressed frames.
std::vector<std::size_t> press_lips(const FastEventFace& actor, Take& take) {
  std::vector<std::size_t> frames;
  const std::size_t upper = actor.face.index("LipUpper"), lower = actor.face.index("LipLower");
  for (const FastEvent& e : actor.events) {
    if (e.kind != FastEventKind::lip_closure) continue;
    for (std::size_t f = frame_at(take, e.hold_start_s); f <= frame_at(take, e.hold_end_s); ++f) {
      frames.push_back(f);
      const Vec3 down = actor.face.head_rotation[f] * Vec3{0.0, -3.0, -2.0};
      for (int k = 0; k < 3; ++k) {
        take.position(f, upper)[k] += down[std::size_t(k)];
        take.position(f, lower)[k] -= down[std::size_t(k)];
      }
    }
  }
  return frames;
}

}  // namespace

TEST_CASE("lips pressed harder than the ROM take, both bones clamped: the contact still holds",
          "[contact][limits]") {
  romface_test::FastEventOptions options;
  options.rate_hz = 120.0;
  const FastEventFace actor = romface_test::make_fast_event_face(options);
  romface_test::FastEventOptions rom_options = options;
  rom_options.head_motion = false;
  rom_options.seed = 2;
  const FastEventFace rom = romface_test::make_fast_event_face(rom_options);
  const json profile = rom_profile(rom, settings_for(FilterType::adaptive, JawMethod::rigid, options.rate_hz));
  const TiltedLips rig(profile, 20.0);
  const Limits limits = limits_of(profile);
  const double gap = contact_gap(rig.skeleton);
  Take pressed = actor.truth;
  const std::vector<std::size_t> frames = press_lips(actor, pressed);
  REQUIRE(frames.size() > 50);

  Solve constrained(profile, mapping_text(limits, gap, true), rig.skeleton);
  Solve unconstrained(profile, mapping_text(limits, gap, false), rig.skeleton);
  const Poses with = constrained.run(pressed, ROMFACE_FRAME_RAW);
  const Poses without = unconstrained.run(pressed, ROMFACE_FRAME_RAW);
  double worst_before = 1e9, worst_after = 1e9;  // least (separation - gap) on the pressed frames
  std::size_t crossed_before = 0, crossed_after = 0;
  for (const std::size_t f : frames) {
    const double before = rig.separation(without[f]) - gap, after = rig.separation(with[f]) - gap;
    worst_before = std::min(worst_before, before);
    worst_after = std::min(worst_after, after);
    crossed_before += before < -1e-6 ? 1 : 0;
    crossed_after += after < -1e-6 ? 1 : 0;
    // Both lip bones clamped across the axis: the upper at its lowest y and its backmost z, the
    // lower at its foremost z (the ROM take's lower lip rose 15.6 mm off its rest in the jaw's
    // frame, so its y is not at a limit here). A straight move along model y would take each
    // further through its z limit.
    INFO("frame " << f);
    const auto at = [&](const Poses& poses, int bone, int j, double limit) {
      return double(poses[f][std::size_t(bone)].translation[j]) ==
             Approx(double(rig.skeleton.rest[std::size_t(bone)].translation[j]) + limit).margin(1e-6);
    };
    CHECK(at(without, lip_upper, 1, limits.min[lip_upper][1]));
    CHECK(at(without, lip_upper, 2, limits.min[lip_upper][2]));
    CHECK(at(without, lip_lower, 2, limits.max[lip_lower][2]));
    // Resolved inside both boxes.
    for (int bone : {lip_upper, lip_lower})
      for (int j = 0; j < 3; ++j) {
        const double offset = double(with[f][std::size_t(bone)].translation[j]) -
                              double(rig.skeleton.rest[std::size_t(bone)].translation[j]);
        CHECK(offset >= limits.min[std::size_t(bone)][std::size_t(j)] - 1e-6);
        CHECK(offset <= limits.max[std::size_t(bone)][std::size_t(j)] + 1e-6);
      }
  }
  std::printf("pressed lips (tilted head, %zu frames): upper lip below lower + gap by %.2f mm at worst "
              "without the contact (%zu frames), %.4f mm with it (%zu frames)\n",
              frames.size(), -1000 * worst_before, crossed_before, -1000 * std::min(0.0, worst_after), crossed_after);
  CHECK(crossed_before == frames.size());
  CHECK(worst_before < -0.001);
  CHECK(crossed_after == 0);
  CHECK(worst_after >= -1e-6);
}
