// A synthetic FaceRobot take with known motion, for the cleaning tests: 37 markers laid out as
// tests/data/fixtures/facerobot.profile.json (head frame: mm, y up, face toward +z), rigid head
// motion (rotation and translation, already non-zero at frame 0), smooth expression motion of the
// face markers, a rigid jaw rotation about the hinge through the jaw ends that carries the chin
// and the lower lip, and a lip-only motion of the lower lip in the jaw's frame. The truth of
// every stage is kept: the head-frame positions and the head pose per frame.
//
// make_fast_event_face() is the same actor performing the fast events of issue 10 ("blinks that
// close"): blinks, B/P/M lip closures in speech, a jaw-only segment and held extremes, with white
// marker jitter over noise-free truth (see FastEventOptions).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "trc.h"

namespace romface_test {

using Vec3 = std::array<double, 3>;

struct Mat3 {
  double m[3][3];
  Vec3 operator*(const Vec3& v) const {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
  }
  Mat3 operator*(const Mat3& o) const {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) r.m[i][j] += m[i][k] * o.m[k][j];
    return r;
  }
};

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double distance(const Vec3& a, const Vec3& b) {
  const Vec3 d = sub(a, b);
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

// Rotation by `angle` radians about the unit `axis` (Rodrigues).
inline Mat3 axis_angle(const Vec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return Mat3{{{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
               {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
               {t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
}

struct FaceMarker {
  const char* name;
  Vec3 rest;
};

inline const std::vector<FaceMarker>& facerobot_layout() {
  static const std::vector<FaceMarker> layout{
      {"LEar", {74.83, 0.12, -10.39}},          {"REar", {-74.57, 0.14, -10.20}},
      {"RBHD", {-54.88, 59.93, -80.12}},        {"LBHD", {54.99, 60.16, -80.18}},
      {"LForehead", {30.09, 62.25, 86.42}},     {"RForehead", {-30.25, 61.65, 85.56}},
      {"NoseBridge", {0.29, 30.27, 94.62}},     {"REyebrowMid", {-23.81, 43.06, 91.85}},
      {"REyebrowEnd", {-46.28, 38.45, 80.41}},  {"ROrbitalUpper", {-33.43, 31.42, 87.63}},
      {"LEyebrowEnd", {45.93, 37.78, 80.22}},   {"LOrbitalUpper", {32.63, 31.36, 88.36}},
      {"LEyebrowMid", {24.05, 43.09, 92.09}},   {"LOrbitalLower", {35.85, 5.14, 84.95}},
      {"LEyelidLower", {32.02, 18.02, 89.86}},  {"LEyelidUpper", {31.69, 25.70, 90.65}},
      {"ROrbitalLower", {-36.48, 5.16, 84.99}}, {"REyelidLower", {-32.45, 18.26, 90.39}},
      {"REyelidUpper", {-32.04, 25.98, 91.36}}, {"LNostrilBulge", {14.14, -4.99, 99.58}},
      {"RNostrilBulge", {-13.70, -4.96, 99.75}}, {"LNostrilBase", {7.84, -13.92, 100.94}},
      {"NoseTip", {0.18, -4.93, 112.25}},       {"RNostrilBase", {-8.31, -14.30, 101.12}},
      {"LLipUpperBend", {12.21, -28.37, 97.88}}, {"LLipLowerBend", {11.53, -42.76, 95.69}},
      {"LPuffer", {39.91, -29.72, 80.05}},      {"LMouthCorner", {25.47, -36.33, 90.39}},
      {"Chin", {-0.21, -70.10, 90.10}},         {"LJawEnd", {60.42, -41.63, 20.07}},
      {"RLipLowerBend", {-12.35, -43.02, 95.97}}, {"LipLower", {0.12, -45.24, 97.50}},
      {"RPuffer", {-40.13, -29.53, 80.44}},     {"RMouthCorner", {-24.61, -36.21, 90.49}},
      {"LipUpper", {-0.23, -25.61, 100.11}},    {"RLipUpperBend", {-12.01, -27.58, 98.16}},
      {"RJawEnd", {-60.40, -42.37, 19.78}}};
  return layout;
}

inline bool is_one_of(const std::string& name, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (name == n) return true;
  return false;
}

struct SyntheticFaceOptions {
  std::size_t frames = 600;
  double rate_hz = 120.0;
  bool head_motion = true;
  double expression_mm = 3.0;   // amplitude of the face markers' own motion
  double jaw_degrees = 15.0;    // jaw opening amplitude (0 at frame 0)
  double lip_only_mm = 2.0;     // the lower lip's motion in the jaw's frame (0 at frame 0)
};

struct SyntheticFace {
  romface::tools::Take take;      // world positions (what a capture records)
  std::vector<Vec3> head_local;   // frames x markers: head frame, jaw motion included
  std::vector<Vec3> jaw_local;    // frames x markers: head frame, jaw motion removed (children)
  std::vector<Mat3> head_rotation;
  std::vector<Vec3> head_translation;
  std::size_t markers = 0;

  // Where marker m of frame f sits once stabilised to frame `rest`'s head pose.
  Vec3 stabilised(std::size_t f, std::size_t m, std::size_t rest = 0) const {
    return add(head_rotation[rest] * head_local[f * markers + m], head_translation[rest]);
  }
  // ... and with the jaw's motion removed from the lower lip too.
  Vec3 jaw_removed(std::size_t f, std::size_t m, std::size_t rest = 0) const {
    return add(head_rotation[rest] * jaw_local[f * markers + m], head_translation[rest]);
  }
  std::size_t index(const std::string& short_name) const {
    return *take.find_marker("FaceRobot_" + short_name);
  }
};

inline SyntheticFace make_synthetic_face(const SyntheticFaceOptions& o = {}) {
  SyntheticFace s;
  const std::vector<FaceMarker>& layout = facerobot_layout();
  const std::size_t markers = layout.size();
  s.markers = markers;
  s.take.marker_names.clear();
  for (const FaceMarker& m : layout) s.take.marker_names.push_back(std::string("FaceRobot_") + m.name);
  s.take.resize(o.frames, markers);
  s.take.data_rate_hz = s.take.camera_rate_hz = s.take.orig_data_rate_hz = o.rate_hz;
  s.take.units = romface::tools::LengthUnit::millimetres;
  s.take.source_name = "synthetic_face.trc";
  s.head_local.resize(o.frames * markers);
  s.jaw_local.resize(o.frames * markers);
  const double pi = 3.14159265358979323846;
  const Vec3 left_jaw = layout[29].rest, right_jaw = layout[36].rest;
  Vec3 hinge = sub(left_jaw, right_jaw);
  hinge = scale(hinge, 1.0 / distance(left_jaw, right_jaw));
  for (std::size_t f = 0; f < o.frames; ++f) {
    const double t = double(f) / o.rate_hz;
    s.take.frame_numbers[f] = long(f) + 1;
    s.take.times[f] = t;
    Mat3 rotation = axis_angle({0, 1, 0}, 0.0);
    Vec3 translation{10.0, 1600.0, -20.0};
    if (o.head_motion) {
      const double yaw = 0.35 * std::sin(2 * pi * 0.21 * t + 0.4);
      const double pitch = 0.17 * std::sin(2 * pi * 0.13 * t + 1.1);
      const double roll = 0.09 * std::sin(2 * pi * 0.31 * t + 2.0);
      rotation = axis_angle({0, 1, 0}, yaw) * axis_angle({1, 0, 0}, pitch) * axis_angle({0, 0, 1}, roll);
      translation = add(translation, {50 * std::sin(2 * pi * 0.07 * t + 0.3),
                                      20 * std::sin(2 * pi * 0.11 * t + 0.9),
                                      40 * std::sin(2 * pi * 0.05 * t + 1.7)});
    }
    s.head_rotation.push_back(rotation);
    s.head_translation.push_back(translation);
    const double jaw_angle = o.jaw_degrees * pi / 180.0 * 0.5 * (1 - std::cos(2 * pi * 0.8 * t));
    const Mat3 jaw = axis_angle(hinge, jaw_angle);
    for (std::size_t m = 0; m < markers; ++m) {
      const std::string name = layout[m].name;
      Vec3 local = layout[m].rest;
      Vec3 without_jaw = local;
      const bool stable = is_one_of(name, {"LEar", "REar", "RBHD", "LBHD", "LForehead", "RForehead",
                                           "NoseBridge", "NoseTip"});
      const bool jaw_marker = is_one_of(name, {"Chin", "LJawEnd", "RJawEnd"});
      const bool lower_lip = is_one_of(name, {"LipLower", "LLipLowerBend", "RLipLowerBend"});
      if (lower_lip) {
        const double w = std::sin(2 * pi * 1.7 * t);
        without_jaw = add(local, {0.3 * o.lip_only_mm * w, o.lip_only_mm * w, 0.5 * o.lip_only_mm * w});
        local = add(jaw * sub(without_jaw, right_jaw), right_jaw);
      } else if (jaw_marker) {
        local = add(jaw * sub(local, right_jaw), right_jaw);
        without_jaw = local;
      } else if (!stable) {
        const double phase = 0.37 * double(m);
        local = add(local, {0.4 * o.expression_mm * std::sin(2 * pi * 0.9 * t + phase),
                            o.expression_mm * std::sin(2 * pi * 1.3 * t + 2 * phase),
                            0.3 * o.expression_mm * std::sin(2 * pi * 0.5 * t + phase)});
        without_jaw = local;
      }
      s.head_local[f * markers + m] = local;
      s.jaw_local[f * markers + m] = without_jaw;
      const Vec3 world = add(rotation * local, translation);
      double* p = s.take.position(f, m);
      for (int k = 0; k < 3; ++k) p[k] = world[std::size_t(k)];
    }
  }
  return s;
}

// Rotation transposed times v (the inverse of a rotation).
inline Vec3 transpose_times(const Mat3& r, const Vec3& v) {
  return {r.m[0][0] * v[0] + r.m[1][0] * v[1] + r.m[2][0] * v[2],
          r.m[0][1] * v[0] + r.m[1][1] * v[1] + r.m[2][1] * v[2],
          r.m[0][2] * v[0] + r.m[1][2] * v[1] + r.m[2][2] * v[2]};
}
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// --- fast events (issue 10) ----------------------------------------------------------------------
//
// The script, in seconds (at any rate):
//   0.0-1.5    rest (head motion only): the jitter segment
//   1.6-4.3    six blinks, both eyes: 80, 100, 120, 150, 200 ms full closures and a 120 ms 60 %
//              one; the upper lid travels kLidClosed (to 0.9 mm from the lower lid) and back,
//              closing in 40 % of the blink, held 15 %, opening in 45 % (raised-cosine ramps)
//   4.6-8.6    speech: the mouth opens and closes at 4.5 syllables/s (2-9 mm lip gap, the jaw
//              carrying most of it), with B/P/M closures of 60, 80, 100, 120, 150 ms at syllable
//              peaks where the upper and lower lip markers meet (gap 0; 40 ms ramps in and out)
//   8.8-9.8    jaw only: one 0 -> 12 -> 0 degree cycle, the lower lip riding the jaw rigidly
//              (no lip-only motion: its jaw_local is its rest)
//   10.5-12.0  held extremes: jaw 20 degrees open and brows 5 mm up, held 1 s
//   12.0-13.5  rest
// Slow expression motion (1 mm, 0.3 Hz) of the cheeks, nose and mouth corners from 4.6 to 12 s.
// The lower-lip markers sit 1.5 mm under their upper partners at rest (LipLower under LipUpper,
// the bends under theirs) so that "the lips meet" means the markers meet.
struct FastEventOptions {
  double rate_hz = 120.0;
  bool head_motion = true;
  double noise_mm = 0.15;  // white jitter (standard deviation per coordinate)
  std::uint64_t seed = 1;
};

enum class FastEventKind { blink, lip_closure };

struct FastEvent {
  FastEventKind kind;
  double start_s, end_s;            // the whole event (ramps included)
  double hold_start_s, hold_end_s;  // closed (lips: gap 0; blink: lid at its extreme)
  double closure;                   // blink: fraction of the full closure (1 = closed)
};

constexpr double kFastEventSeconds = 13.5;
constexpr double kLipRestGap = 1.5;  // mm
inline const Vec3& lid_closed_offset() {
  static const Vec3 v{0.0, -6.8, 0.9};  // upper lid, closed minus rest (head frame, mm)
  return v;
}

inline const std::vector<FastEvent>& fast_event_script() {
  static const std::vector<FastEvent> events = [] {
    std::vector<FastEvent> e;
    const double blink_at[] = {1.6, 2.05, 2.5, 2.95, 3.45, 4.0};
    const double blink_ms[] = {80, 100, 120, 150, 200, 120};
    const double blink_closure[] = {1, 1, 1, 1, 1, 0.6};
    for (int i = 0; i < 6; ++i) {
      const double d = blink_ms[i] / 1000.0;
      e.push_back({FastEventKind::blink, blink_at[i], blink_at[i] + d, blink_at[i] + 0.4 * d,
                   blink_at[i] + 0.55 * d, blink_closure[i]});
    }
    // Centred on syllable peaks (the mouth wide open, 6-9 mm): the lips close from there.
    const int syllable[] = {1, 4, 7, 10, 13};
    const double lip_ms[] = {60, 80, 100, 120, 150};
    for (int i = 0; i < 5; ++i) {
      const double hold = lip_ms[i] / 1000.0;
      const double at = 4.6 + (syllable[i] + 0.5) / 4.5 - 0.04 - hold / 2;
      e.push_back({FastEventKind::lip_closure, at, at + hold + 0.08, at + 0.04, at + 0.04 + hold, 1.0});
    }
    return e;
  }();
  return events;
}

// 0 -> 1 over [a, a + ramp], 1 until b, 1 -> 0 over [b, b + ramp_out] (raised cosine).
inline double plateau(double t, double a, double ramp, double b, double ramp_out) {
  const double pi = 3.14159265358979323846;
  if (t <= a || t >= b + ramp_out) return 0.0;
  if (t < a + ramp) return 0.5 - 0.5 * std::cos(pi * (t - a) / ramp);
  if (t <= b) return 1.0;
  return 0.5 + 0.5 * std::cos(pi * (t - b) / ramp_out);
}

// Deterministic standard normal (splitmix64 + Box-Muller): the same jitter on every platform.
struct NormalSequence {
  std::uint64_t state;
  double uniform() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (double(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double next() {
    const double u = uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
  }
};

struct FastEventFace {
  SyntheticFace face;            // face.take: the recorded (noisy) take; head_local: truth
  romface::tools::Take truth;    // noise-free world positions
  std::vector<FastEvent> events;
  double rest_first_s = 0.25, rest_last_s = 1.35;  // the jitter segment

  // Marker m of frame f in the head frame of frame f, from a take's world positions.
  Vec3 local(const romface::tools::Take& take, std::size_t f, std::size_t m) const {
    const double* p = take.position(f, m);
    return transpose_times(face.head_rotation[f], sub({p[0], p[1], p[2]}, face.head_translation[f]));
  }
  Vec3 true_local(std::size_t f, std::size_t m) const { return face.head_local[f * face.markers + m]; }
  Vec3 rest_local(std::size_t m) const { return facerobot_layout_fast()[m].rest; }

  static const std::vector<FaceMarker>& facerobot_layout_fast() {
    static const std::vector<FaceMarker> layout = [] {
      std::vector<FaceMarker> l = facerobot_layout();
      auto at = [&](const char* name) -> FaceMarker& {
        for (FaceMarker& m : l)
          if (std::string(m.name) == name) return m;
        return l[0];
      };
      const Vec3 down = scale({0.0, -1.0, -0.25}, kLipRestGap / std::sqrt(1.0625));
      at("LipLower").rest = add(at("LipUpper").rest, down);
      at("LLipLowerBend").rest = add(at("LLipUpperBend").rest, down);
      at("RLipLowerBend").rest = add(at("RLipUpperBend").rest, down);
      return l;
    }();
    return layout;
  }
};

inline FastEventFace make_fast_event_face(const FastEventOptions& o = {}) {
  FastEventFace out;
  out.events = fast_event_script();
  SyntheticFace& s = out.face;
  const std::vector<FaceMarker>& layout = FastEventFace::facerobot_layout_fast();
  const std::size_t markers = layout.size();
  const std::size_t frames = std::size_t(std::lround(kFastEventSeconds * o.rate_hz));
  s.markers = markers;
  s.take.marker_names.clear();
  for (const FaceMarker& m : layout) s.take.marker_names.push_back(std::string("FaceRobot_") + m.name);
  s.take.resize(frames, markers);
  s.take.data_rate_hz = s.take.camera_rate_hz = s.take.orig_data_rate_hz = o.rate_hz;
  s.take.units = romface::tools::LengthUnit::millimetres;
  s.take.source_name = "fast_events.trc";
  s.head_local.resize(frames * markers);
  s.jaw_local.resize(frames * markers);
  const double pi = 3.14159265358979323846;
  auto index = [&](const char* name) {
    for (std::size_t m = 0; m < markers; ++m)
      if (std::string(layout[m].name) == name) return m;
    return markers;
  };
  const Vec3 left_jaw = layout[index("LJawEnd")].rest, right_jaw = layout[index("RJawEnd")].rest;
  const Vec3 hinge = scale(sub(left_jaw, right_jaw), 1.0 / distance(left_jaw, right_jaw));
  const Vec3 lip_down = scale({0.0, -1.0, -0.25}, 1.0 / std::sqrt(1.0625));
  NormalSequence noise{o.seed};
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = double(f) / o.rate_hz;
    s.take.frame_numbers[f] = long(f) + 1;
    s.take.times[f] = t;
    Mat3 rotation = axis_angle({0, 1, 0}, 0.0);
    Vec3 translation{10.0, 1600.0, -20.0};
    if (o.head_motion) {
      const double yaw = 0.35 * std::sin(2 * pi * 0.21 * t + 0.4);
      const double pitch = 0.17 * std::sin(2 * pi * 0.13 * t + 1.1);
      const double roll = 0.09 * std::sin(2 * pi * 0.31 * t + 2.0);
      rotation = axis_angle({0, 1, 0}, yaw) * axis_angle({1, 0, 0}, pitch) * axis_angle({0, 0, 1}, roll);
      translation = add(translation, {50 * std::sin(2 * pi * 0.07 * t + 0.3),
                                      20 * std::sin(2 * pi * 0.11 * t + 0.9),
                                      40 * std::sin(2 * pi * 0.05 * t + 1.7)});
    }
    s.head_rotation.push_back(rotation);
    s.head_translation.push_back(translation);

    // Eyelids: the blink envelope (0 open .. closure).
    double lid = 0.0;
    for (const FastEvent& e : out.events)
      if (e.kind == FastEventKind::blink)
        lid += e.closure * plateau(t, e.start_s, e.hold_start_s - e.start_s, e.hold_end_s,
                                   e.end_s - e.hold_end_s);
    // Mouth: the jaw's angle (degrees) and the lip gap (mm) beyond the rest gap.
    double jaw_degrees = 0.0, gap = 0.0;
    const double speech = plateau(t, 4.6, 0.2, 8.4, 0.2);
    if (speech > 0.0) {
      const double syllable = 0.5 - 0.5 * std::cos(2 * pi * 4.5 * (t - 4.6));
      const double opening = speech * (0.5 + 7.5 * syllable * (0.75 + 0.25 * std::sin(2 * pi * 0.7 * t)));
      double closed = 0.0;
      for (const FastEvent& e : out.events)
        if (e.kind == FastEventKind::lip_closure)
          closed = std::max(closed, plateau(t, e.start_s, e.hold_start_s - e.start_s, e.hold_end_s,
                                            e.end_s - e.hold_end_s));
      // Open by `opening`; closed means gap 0 (kLipRestGap below rest).
      gap = (1.0 - closed) * opening - closed * kLipRestGap;
      jaw_degrees = 0.7 * std::max(0.0, gap);
    }
    // Jaw only: one smooth 0 -> 12 -> 0 degree cycle in which the lower lip rides the jaw
    // rigidly and nothing else moves (its motion without the jaw is its rest).
    const bool jaw_only = t >= 8.8 && t < 9.8;
    if (jaw_only) {
      jaw_degrees = 12.0 * (0.5 - 0.5 * std::cos(2 * pi * 1.0 * (t - 8.8)));
      gap = 0.0;
    }
    const double held = plateau(t, 10.5, 0.25, 11.5, 0.25);
    if (held > 0.0) {
      jaw_degrees = 20.0 * held;
      gap = 0.6 * jaw_degrees;
    }
    const Mat3 jaw = axis_angle(hinge, jaw_degrees * pi / 180.0);
    const Mat3 jaw_back = axis_angle(hinge, -jaw_degrees * pi / 180.0);
    const double expression = plateau(t, 4.6, 0.5, 11.5, 0.5);
    for (std::size_t m = 0; m < markers; ++m) {
      const std::string name = layout[m].name;
      Vec3 local = layout[m].rest;
      Vec3 without_jaw = local;
      const bool stable = is_one_of(name, {"LEar", "REar", "RBHD", "LBHD", "LForehead", "RForehead",
                                           "NoseBridge", "NoseTip"});
      const bool jaw_marker = is_one_of(name, {"Chin", "LJawEnd", "RJawEnd"});
      const bool upper_lip = is_one_of(name, {"LipUpper", "LLipUpperBend", "RLipUpperBend"});
      const bool lower_lip = is_one_of(name, {"LipLower", "LLipLowerBend", "RLipLowerBend"});
      const bool lid_upper = is_one_of(name, {"LEyelidUpper", "REyelidUpper"});
      const bool lid_lower = is_one_of(name, {"LEyelidLower", "REyelidLower"});
      const bool brow = is_one_of(name, {"LEyebrowMid", "REyebrowMid", "LEyebrowEnd", "REyebrowEnd",
                                         "LOrbitalUpper", "ROrbitalUpper"});
      // The upper lip lifts a little as the mouth opens.
      const Vec3 upper_lift{0.0, 0.08 * std::max(0.0, gap), 0.03 * std::max(0.0, gap)};
      if (upper_lip) {
        local = add(local, upper_lift);
        without_jaw = local;
      } else if (lower_lip && jaw_only) {
        local = add(jaw * sub(local, right_jaw), right_jaw);
        without_jaw = layout[m].rest;
      } else if (lower_lip) {
        // Under its upper partner by the gap (the partner's rest + lift + (rest gap + gap) down).
        local = add(add(local, upper_lift), scale(lip_down, gap));
        without_jaw = add(jaw_back * sub(local, right_jaw), right_jaw);
      } else if (jaw_marker) {
        local = add(jaw * sub(local, right_jaw), right_jaw);
        without_jaw = local;
      } else if (lid_upper) {
        local = add(local, scale(lid_closed_offset(), lid));
        without_jaw = local;
      } else if (lid_lower) {
        local = add(local, {0.0, 0.4 * lid, 0.0});
        without_jaw = local;
      } else if (brow) {
        local = add(local, {0.0, 5.0 * held, 0.5 * held});
        without_jaw = local;
      } else if (!stable) {
        const double phase = 0.37 * double(m);
        local = add(local, scale({0.4 * std::sin(2 * pi * 0.3 * t + phase),
                                  std::sin(2 * pi * 0.3 * t + 2 * phase), 0.0},
                                 expression));
        without_jaw = local;
      }
      s.head_local[f * markers + m] = local;
      s.jaw_local[f * markers + m] = without_jaw;
    }
  }
  out.truth = s.take;
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < markers; ++m) {
      const Vec3 world = add(s.head_rotation[f] * s.head_local[f * markers + m], s.head_translation[f]);
      double* truth = out.truth.position(f, m);
      double* recorded = s.take.position(f, m);
      for (int k = 0; k < 3; ++k) {
        truth[k] = world[std::size_t(k)];
        recorded[k] = world[std::size_t(k)] + o.noise_mm * noise.next();
      }
    }
  return out;
}

// Blank `length` frames of marker m from `start` (all three axes).
inline void blank(romface::tools::Take& take, std::size_t m, std::size_t start, std::size_t length) {
  for (std::size_t f = start; f < start + length; ++f)
    for (int k = 0; k < 3; ++k) take.position(f, m)[k] = std::nan("");
}

}  // namespace romface_test
