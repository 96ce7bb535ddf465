// The whole-face fit ("method": "solve", docs/method.md section 4.9) on a small synthetic mouth:
// markers on skin that several bones share (weights as a skinning gives them), a ROM take of each
// bone alone to its limits for the profile, then random performances solved with `rom` and
// `solve`. The fit must bring the bones back where `rom` cannot separate them, stay inside the
// limits, ignore a ghost marker, never allocate and repeat itself exactly.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "test_rigs.h"

using namespace romface_test;

namespace {

struct SkinPoint {
  std::string marker;
  glm::dvec3 rest;  // model space, metres
  std::vector<std::pair<size_t, double>> weights;
};

struct Mouth {
  Skeleton skeleton;
  std::vector<SkinPoint> points;
  std::vector<size_t> driven;  // skeleton bones driven
  std::vector<std::string> own_marker;
  double limit = 0.004;        // +-4 mm local position limits
  double jaw_max = 0.35;       // radians
  size_t jaw = 0;

  Mouth() {
    skeleton.add("head", -1, glm::vec3(0, 0, 0));
    skeleton.add("jaw", 0, glm::vec3(0, -0.03f, 0.02f));
    jaw = 1;
    skeleton.add("lower_c", 1, glm::vec3(0, -0.01f, 0.06f));
    skeleton.add("lower_l", 1, glm::vec3(0.02f, -0.008f, 0.055f));
    skeleton.add("lower_r", 1, glm::vec3(-0.02f, -0.008f, 0.055f));
    skeleton.add("upper_c", 0, glm::vec3(0, -0.025f, 0.085f));
    skeleton.add("upper_l", 0, glm::vec3(0.02f, -0.027f, 0.08f));
    skeleton.add("upper_r", 0, glm::vec3(-0.02f, -0.027f, 0.08f));
    driven = {1, 2, 3, 4, 5, 6, 7};
    own_marker = {"chin", "m_lower_c", "m_lower_l", "m_lower_r", "m_upper_c", "m_upper_l",
                  "m_upper_r"};
    const std::vector<glm::dmat4> rest = compose(skeleton.parents, skeleton.rest);
    auto at = [&](size_t b, glm::dvec3 off) { return glm::dvec3(rest[b][3]) + off; };
    points = {
        {"chin", at(1, {0, -0.03, 0.06}), {{1, 1.0}}},
        {"m_lower_c", at(2, {0, 0, 0.004}), {{2, 0.6}, {3, 0.2}, {4, 0.2}}},
        {"m_lower_l", at(3, {0.003, 0, 0.003}), {{3, 0.45}, {2, 0.35}, {1, 0.2}}},
        {"m_lower_r", at(4, {-0.003, 0, 0.003}), {{4, 0.45}, {2, 0.35}, {1, 0.2}}},
        {"m_upper_c", at(5, {0, 0, 0.004}), {{5, 0.6}, {6, 0.2}, {7, 0.2}}},
        {"m_upper_l", at(6, {0.003, 0, 0.003}), {{6, 0.5}, {5, 0.3}, {0, 0.2}}},
        {"m_upper_r", at(7, {-0.003, 0, 0.003}), {{7, 0.5}, {5, 0.3}, {0, 0.2}}},
        {"m_corner_l", at(6, {0.012, -0.01, -0.01}), {{6, 0.4}, {3, 0.4}, {0, 0.2}}},
        {"m_corner_r", at(7, {-0.012, -0.01, -0.01}), {{7, 0.4}, {4, 0.4}, {0, 0.2}}},
    };
  }

  // Local poses from per-bone parameters: 3 offsets each (positional), the jaw's angle.
  std::vector<romface_transform> pose(const std::vector<glm::dvec3>& offsets, double jaw_angle) const {
    std::vector<romface_transform> p = skeleton.rest;
    const glm::quat q = glm::angleAxis(float(jaw_angle), glm::vec3(1, 0, 0));
    p[jaw].rotation[0] = q.x;
    p[jaw].rotation[1] = q.y;
    p[jaw].rotation[2] = q.z;
    p[jaw].rotation[3] = q.w;
    for (size_t i = 1; i < driven.size(); ++i)
      for (int j = 0; j < 3; ++j) p[driven[i]].translation[j] += float(offsets[i][j]);
    return p;
  }

  // The skin points under local poses (linear blend skinning), capture mm.
  std::vector<float> markers(const std::vector<romface_transform>& locals) const {
    const std::vector<glm::dmat4> rest = compose(skeleton.parents, skeleton.rest);
    const std::vector<glm::dmat4> now = compose(skeleton.parents, locals);
    std::vector<float> out;
    for (const SkinPoint& s : points) {
      glm::dvec3 p(0.0);
      for (const auto& w : s.weights)
        p += w.second * glm::dvec3(now[w.first] * glm::inverse(rest[w.first]) * glm::dvec4(s.rest, 1.0));
      for (int j = 0; j < 3; ++j) out.push_back(float(1000.0 * p[j]));
    }
    return out;
  }

  // Profile from a ROM take: every parameter alone to each limit.
  json profile() const {
    std::vector<glm::dvec3> lo(points.size(), glm::dvec3(1e30)), hi(points.size(), glm::dvec3(-1e30));
    auto visit = [&](const std::vector<float>& m) {
      for (size_t k = 0; k < points.size(); ++k)
        for (int j = 0; j < 3; ++j) {
          lo[k][j] = std::min(lo[k][j], double(m[3 * k + j]));
          hi[k][j] = std::max(hi[k][j], double(m[3 * k + j]));
        }
    };
    std::vector<glm::dvec3> zero(driven.size(), glm::dvec3(0.0));
    visit(markers(pose(zero, 0.0)));
    visit(markers(pose(zero, jaw_max)));
    for (size_t i = 1; i < driven.size(); ++i)
      for (int j = 0; j < 3; ++j)
        for (double s : {-limit, limit}) {
          std::vector<glm::dvec3> o = zero;
          o[i][j] = s;
          visit(markers(pose(o, 0.0)));
        }
    json list = json::array();
    const std::vector<float> rest = markers(pose(zero, 0.0));
    for (size_t k = 0; k < points.size(); ++k)
      list.push_back(marker_json(points[k].marker,
                                 glm::vec3(rest[3 * k], rest[3 * k + 1], rest[3 * k + 2]),
                                 glm::vec3(lo[k]), glm::vec3(hi[k])));
    return profile_json(list);
  }

  json mapping(const char* method, double prior = -1.0, bool attachments = true) const {
    json bones = json::array();
    bones.push_back({{"bone", "jaw"},
                     {"marker", "chin"},
                     {"drive", "rotation"},
                     {"rotation", {{{"axis", {1, 0, 0}}, {"driver", "-y"}, {"min_deg", 0.0},
                                    {"max_deg", jaw_max * 180.0 / 3.14159265358979}}}}});
    for (size_t i = 1; i < driven.size(); ++i)
      bones.push_back({{"bone", skeleton.names[driven[i]]},
                       {"marker", own_marker[i]},
                       {"limits", {{"min", {-limit, -limit, -limit}}, {"max", {limit, limit, limit}}}}});
    json m = mapping_json(bones, method);
    m["capture_to_model"] = {{"axes", {"x", "y", "z"}}, {"scale", 0.001}};
    if (prior >= 0.0) m["solve"] = {{"prior", prior}};
    if (attachments) {
      json list = json::array();
      for (const SkinPoint& s : points) {
        json w = json::object();
        for (const auto& bw : s.weights) w[skeleton.names[bw.first]] = bw.second;
        list.push_back({{"marker", s.marker}, {"position", {s.rest.x, s.rest.y, s.rest.z}}, {"weights", w}});
      }
      m["attachments"] = {{"markers", list}};
    }
    return m;
  }
};

struct Built {
  Profile profile;
  Mapping mapping;
  Rig rig;
  Skeleton skeleton;
};

void build(const Mouth& mouth, const char* method, Built& b, double prior = -1.0,
           const romface_allocator* allocator = nullptr) {
  romface_error err{};
  REQUIRE(load_profile(mouth.profile(), &b.profile.p, &err) == ROMFACE_OK);
  const romface_result loaded = load_mapping(mouth.mapping(method, prior), &b.mapping.m, &err);
  INFO(err.path << ": " << err.message);
  REQUIRE(loaded == ROMFACE_OK);
  b.skeleton = mouth.skeleton;
  const romface_skeleton_desc sd = b.skeleton.desc();
  romface_rig_desc rd{};
  if (allocator) rd.allocator = *allocator;
  const romface_result made = romface_rig_create(b.profile.p, b.mapping.m, &sd, &rd, &b.rig.r, &err);
  INFO(err.path << ": " << err.message);
  REQUIRE(made == ROMFACE_OK);
}

// Per-parameter error as a fraction of its range, over frames.
struct Errors {
  double sum_sq = 0.0, worst = 0.0;
  size_t n = 0;
  void add(double e) {
    sum_sq += e * e;
    worst = std::max(worst, std::fabs(e));
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / double(n)) : 0.0; }
};

double jaw_angle_of(const romface_transform& t) {
  return 2.0 * std::atan2(double(t.rotation[0]), double(t.rotation[3]));
}

// A performance of `frames` frames at 60 Hz (fixed seed): every parameter on its own smooth
// curve (two sines, 0.2-1.2 Hz, within 90 % of each side's range); true poses and markers.
struct Performance {
  std::vector<std::vector<romface_transform>> truth;
  std::vector<std::vector<float>> markers;
  std::vector<double> jaw;
};
Performance perform(const Mouth& mouth, int frames, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> hz(0.2, 1.2), phase(0.0, 6.2831853);
  struct Curve {
    double f1, p1, f2, p2;
    double at(double t) const {
      return 0.45 * (std::sin(6.2831853 * f1 * t + p1) + std::sin(6.2831853 * f2 * t + p2));
    }
  };
  std::vector<Curve> curves(3 * mouth.driven.size());
  for (Curve& c : curves) c = Curve{hz(rng), phase(rng), hz(rng), phase(rng)};
  Performance p;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 60.0;
    std::vector<glm::dvec3> offsets(mouth.driven.size(), glm::dvec3(0.0));
    for (size_t i = 1; i < mouth.driven.size(); ++i)
      for (int j = 0; j < 3; ++j) offsets[i][j] = curves[3 * i + j].at(t) * mouth.limit;
    p.jaw.push_back((0.5 + 0.5 * curves[0].at(t)) * mouth.jaw_max);
    p.truth.push_back(mouth.pose(offsets, p.jaw.back()));
    p.markers.push_back(mouth.markers(p.truth.back()));
  }
  return p;
}

// Every frame solved: its poses; errors against the truth; the worst fit RMS (model units).
struct Solved {
  std::vector<std::vector<romface_transform>> poses;
  Errors errors;
  double worst_fit_rms = 0.0;
  bool inside = true;
};
// `prior` >= 0: the solver's solve prior set to it first.
Solved solve_all(const Mouth& mouth, const Built& b, const Performance& perf, float prior = -1.0f) {
  romface_solver_desc desc = romface_default_solver_desc();
  desc.stabilise = 0;
  Solver s;
  REQUIRE(romface_solver_create(b.rig.r, &desc, &s.s, nullptr) == ROMFACE_OK);
  if (prior >= 0.0f) REQUIRE(romface_solver_set_solve_prior(s.s, prior) == ROMFACE_OK);
  Solved out;
  const size_t n = mouth.skeleton.names.size();
  for (size_t f = 0; f < perf.markers.size(); ++f) {
    std::vector<romface_transform> pose(n);
    const romface_frame frame{perf.markers[f].data(), mouth.points.size(), double(f) / 60.0,
                              ROMFACE_FRAME_CLEANED};
    REQUIRE(romface_solve(s.s, &frame, pose.data(), n) == ROMFACE_OK);
    romface_frame_info info{};
    romface_solver_frame_info(s.s, &info);
    out.worst_fit_rms = std::max(out.worst_fit_rms, double(info.fit_rms));
    const std::vector<romface_transform>& truth = perf.truth[f];
    for (size_t i = 1; i < mouth.driven.size(); ++i) {
      const size_t bone = mouth.driven[i];
      for (int j = 0; j < 3; ++j) {
        const double lo = double(mouth.skeleton.rest[bone].translation[j]) - mouth.limit;
        const double v = double(pose[bone].translation[j]);
        out.inside = out.inside && v >= lo - 1e-6 && v <= lo + 2 * mouth.limit + 1e-6;
        out.errors.add((v - double(truth[bone].translation[j])) / (2 * mouth.limit));
      }
    }
    const double angle = jaw_angle_of(pose[mouth.jaw]);
    out.inside = out.inside && angle >= -1e-5 && angle <= mouth.jaw_max + 1e-5;
    out.errors.add((angle - perf.jaw[f]) / mouth.jaw_max);
    out.poses.push_back(std::move(pose));
  }
  return out;
}

}  // namespace

TEST_CASE("face fit: bones sharing skin come back where rom cannot separate them") {
  const Mouth mouth;
  const Performance perf = perform(mouth, 200);
  Built rom, fit, exact;
  build(mouth, "rom", rom);
  build(mouth, "solve", fit);
  build(mouth, "solve", exact, 0.00002);
  const Solved by_rom = solve_all(mouth, rom, perf);
  const Solved by_fit = solve_all(mouth, fit, perf);
  const Solved by_exact = solve_all(mouth, exact, perf);
  INFO("rom: RMS " << 100 * by_rom.errors.rms() << " %, worst " << 100 * by_rom.errors.worst
                   << " %; solve: RMS " << 100 * by_fit.errors.rms() << " %, worst "
                   << 100 * by_fit.errors.worst << " %; prior 0.001: RMS "
                   << 100 * by_exact.errors.rms() << " %");
  CHECK(by_rom.errors.rms() > 0.15);  // the shared skin defeats per-bone mapping (21.9 %)
  CHECK(by_fit.errors.rms() < 0.5 * by_rom.errors.rms());  // the bar (4.9 %)
  CHECK(by_fit.inside);
  CHECK(by_fit.worst_fit_rms < 0.0005);  // half a millimetre
  // With a fainter prior the fit finds the pose the markers say.
  CHECK(by_exact.errors.rms() < 0.005);
  CHECK(by_exact.worst_fit_rms < 0.00002);
  CHECK(by_exact.inside);
}

// Outliers. In this small mouth each lip bone has one marker of its own, seen by the others only
// through shared skin: a bone whose own marker is swapped away is barely seen for those frames
// (held toward its last fit), so the bar is on the other bones. The round trip through the
// MakeHuman head (41 markers) measures every bone against the clean solve.
TEST_CASE("face fit: a ghost 20 mm away and two markers swapped for 30 frames barely move the other bones") {
  const Mouth mouth;
  const Performance clean = perform(mouth, 120);
  Performance bad = clean;
  for (size_t f = 0; f < bad.markers.size(); ++f) bad.markers[f][3 * 7 + 1] += 20.0f;  // corner_l
  for (size_t f = 40; f < 70; ++f)  // the markers of lower_l and upper_l swapped
    for (int j = 0; j < 3; ++j) std::swap(bad.markers[f][3 * 2 + j], bad.markers[f][3 * 5 + j]);
  Built fit;
  build(mouth, "solve", fit);
  const Solved a = solve_all(mouth, fit, clean);
  const Solved b = solve_all(mouth, fit, bad);
  double others = 0.0, swapped = 0.0;
  for (size_t f = 0; f < a.poses.size(); ++f)
    for (size_t i = 1; i < mouth.driven.size(); ++i)
      for (int j = 0; j < 3; ++j) {
        const size_t bone = mouth.driven[i];
        const double d = std::fabs(double(a.poses[f][bone].translation[j]) -
                                   double(b.poses[f][bone].translation[j])) /
                         (2 * mouth.limit);
        double& worst = (bone == 3 || bone == 6) ? swapped : others;
        worst = std::max(worst, d);
      }
  INFO("largest move from the clean solve: other bones " << 100 * others << " %, the two bones "
                                                         << 100 * swapped << " %");
  CHECK(others < 0.2);  // 1.4 % measured (the two bones: 2.4 %), as before issue 25's speed work
  CHECK(b.inside);
}

TEST_CASE("face fit: missing markers are left out, garbage stays finite and inside the limits") {
  const Mouth mouth;
  Performance perf = perform(mouth, 60);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t f = 0; f < perf.markers.size(); ++f)
    for (int j = 0; j < 3; ++j) {
      if (f % 3 == 0) perf.markers[f][3 * 2 + j] = nan;
      if (f > 30) perf.markers[f][3 * 0 + j] = f % 2 ? 1e5f : -1e5f;  // the chin way off
    }
  Built fit;
  build(mouth, "solve", fit);
  const Solved s = solve_all(mouth, fit, perf);
  CHECK(s.inside);
  for (const auto& frame : s.poses)
    for (const romface_transform& t : frame) CHECK(finite_pose(t));
}

TEST_CASE("face fit: deterministic, reset starts over, no allocation while solving") {
  const Mouth mouth;
  const Performance perf = perform(mouth, 100, 11);
  AllocationCounter counter;
  const romface_allocator allocator = counter.allocator();
  Built fit;
  build(mouth, "solve", fit, -1.0, &allocator);
  romface_solver_desc desc = romface_default_solver_desc();
  desc.stabilise = 0;
  desc.allocator = allocator;
  Solver s1, s2;
  REQUIRE(romface_solver_create(fit.rig.r, &desc, &s1.s, nullptr) == ROMFACE_OK);
  REQUIRE(romface_solver_create(fit.rig.r, &desc, &s2.s, nullptr) == ROMFACE_OK);
  const long before = counter.allocations;
  const size_t n = mouth.skeleton.names.size();
  std::vector<romface_transform> p1(n), p2(n);
  for (int pass = 0; pass < 100; ++pass)
    for (size_t f = 0; f < perf.markers.size(); ++f) {
      const romface_frame frame{perf.markers[f].data(), mouth.points.size(),
                                double(pass * 100 + int(f)) / 60.0, ROMFACE_FRAME_CLEANED};
      REQUIRE(romface_solve(s1.s, &frame, p1.data(), n) == ROMFACE_OK);
      REQUIRE(romface_solve(s2.s, &frame, p2.data(), n) == ROMFACE_OK);
      REQUIRE(std::memcmp(p1.data(), p2.data(), sizeof(romface_transform) * n) == 0);
    }
  CHECK(counter.allocations == before);  // 10,000 frames on each solver
  // After a reset the solver repeats a fresh one's first frame exactly.
  Solver fresh;
  REQUIRE(romface_solver_create(fit.rig.r, &desc, &fresh.s, nullptr) == ROMFACE_OK);
  romface_solver_reset(s1.s);
  const romface_frame first{perf.markers[0].data(), mouth.points.size(), 0.0,
                            ROMFACE_FRAME_CLEANED};
  REQUIRE(romface_solve(s1.s, &first, p1.data(), n) == ROMFACE_OK);
  REQUIRE(romface_solve(fresh.s, &first, p2.data(), n) == ROMFACE_OK);
  CHECK(std::memcmp(p1.data(), p2.data(), sizeof(romface_transform) * n) == 0);
}

TEST_CASE("face fit: solve needs attachments, the mapping's solve settings are checked, the prior is set live") {
  const Mouth mouth;
  romface_error err{};
  Profile profile;
  REQUIRE(load_profile(mouth.profile(), &profile.p, &err) == ROMFACE_OK);
  Skeleton skeleton = mouth.skeleton;
  const romface_skeleton_desc sd = skeleton.desc();
  {  // a rom mapping without attachments: the solver cannot be switched to solve
    Mapping m;
    REQUIRE(load_mapping(mouth.mapping("rom", -1.0, false), &m.m, &err) == ROMFACE_OK);
    Rig rig;
    REQUIRE(romface_rig_create(profile.p, m.m, &sd, nullptr, &rig.r, &err) == ROMFACE_OK);
    Solver s;
    REQUIRE(romface_solver_create(rig.r, nullptr, &s.s, &err) == ROMFACE_OK);
    CHECK(romface_solver_set_method(s.s, ROMFACE_METHOD_SOLVE) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(romface_solver_set_solve_prior(s.s, 0.1f) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(romface_solver_solve_prior(s.s) == 0.0f);
    CHECK(romface_solver_set_method(s.s, ROMFACE_METHOD_ROM) == ROMFACE_OK);
    romface_solver_desc desc = romface_default_solver_desc();
    desc.method = ROMFACE_METHOD_SOLVE;
    Solver refused;
    CHECK(romface_solver_create(rig.r, &desc, &refused.s, &err) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(std::string(err.message).find("attachments") != std::string::npos);
    CHECK(refused.s == nullptr);
  }
  {  // "method": "solve" without attachments: refused when the solver is made
    Mapping m;
    REQUIRE(load_mapping(mouth.mapping("solve", -1.0, false), &m.m, &err) == ROMFACE_OK);
    Rig rig;
    REQUIRE(romface_rig_create(profile.p, m.m, &sd, nullptr, &rig.r, &err) == ROMFACE_OK);
    Solver s;
    CHECK(romface_solver_create(rig.r, nullptr, &s.s, &err) == ROMFACE_ERROR_INVALID_VALUE);
  }
  struct Case {
    json solve;
    const char* path;
  };
  for (const Case& c : {Case{{{"prior", -1}}, "solve.prior"},
                        Case{{{"iterations", 0}}, "solve.iterations"},
                        Case{{{"iterations", 65}}, "solve.iterations"},
                        Case{{{"iterations", 2.5}}, "solve.iterations"},
                        Case{{{"robust_scale", 0}}, "solve.robust_scale"},
                        Case{{{"prior", 0.1}, {"priors", 1}}, "solve.priors"}}) {
    json doc = mouth.mapping("solve");
    doc["solve"] = c.solve;
    Mapping m;
    CHECK(load_mapping(doc, &m.m, &err) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(std::string(err.path) == c.path);
  }
  {  // the prior, live
    Built fit;
    build(mouth, "solve", fit);
    Solver s;
    REQUIRE(romface_solver_create(fit.rig.r, nullptr, &s.s, &err) == ROMFACE_OK);
    CHECK(romface_solver_solve_prior(s.s) == Approx(0.001f));
    CHECK(romface_solver_set_solve_prior(s.s, 0.05f) == ROMFACE_OK);
    CHECK(romface_solver_solve_prior(s.s) == Approx(0.05f));
    CHECK(romface_solver_set_solve_prior(s.s, -1.0f) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(romface_solver_set_solve_prior(s.s, std::numeric_limits<float>::quiet_NaN()) ==
          ROMFACE_ERROR_INVALID_VALUE);
    CHECK(romface_solver_set_solve_prior(nullptr, 0.1f) == ROMFACE_ERROR_INVALID_ARGUMENT);
    CHECK(romface_solver_solve_prior(s.s) == Approx(0.05f));
    CHECK(romface_solver_solve_prior(nullptr) == 0.0f);
  }
  {  // a solver on a solve mapping switches to rom and back
    Built fit;
    build(mouth, "solve", fit);
    Solver s;
    REQUIRE(romface_solver_create(fit.rig.r, nullptr, &s.s, &err) == ROMFACE_OK);
    CHECK(romface_solver_set_method(s.s, ROMFACE_METHOD_ROM) == ROMFACE_OK);
    CHECK(romface_solver_set_method(s.s, ROMFACE_METHOD_DEFAULT) == ROMFACE_OK);
    CHECK(romface_solver_set_method(s.s, ROMFACE_METHOD_SOLVE) == ROMFACE_OK);
  }
}

namespace {
// The mouth's rig with bones[2] (mouth.driven[2]) given its own "prior".
void build_with_own_prior(const Mouth& mouth, double own, Built& b) {
  romface_error err{};
  json doc = mouth.mapping("solve");
  doc["bones"][2]["prior"] = own;
  REQUIRE(load_profile(mouth.profile(), &b.profile.p, &err) == ROMFACE_OK);
  REQUIRE(load_mapping(doc, &b.mapping.m, &err) == ROMFACE_OK);
  b.skeleton = mouth.skeleton;
  const romface_skeleton_desc sd = b.skeleton.desc();
  REQUIRE(romface_rig_create(b.profile.p, b.mapping.m, &sd, nullptr, &b.rig.r, &err) ==
          ROMFACE_OK);
}

// RMS distance (share of the range) of bone driven[2] and of the other lip bones from rom's pose,
// solving `b` with the solver's prior set to `prior`.
void off_rom(const Mouth& mouth, const Built& b, const Performance& perf, const Solved& by_rom,
             float prior, Errors& own, Errors& others) {
  const Solved solved = solve_all(mouth, b, perf, prior);
  for (size_t f = 0; f < perf.markers.size(); ++f)
    for (size_t i = 1; i < mouth.driven.size(); ++i)
      for (int j = 0; j < 3; ++j) {
        const size_t bone = mouth.driven[i];
        const double d = double(solved.poses[f][bone].translation[j]) -
                         double(by_rom.poses[f][bone].translation[j]);
        (i == 2 ? own : others).add(d / (2 * mouth.limit));
      }
}
}  // namespace

// A bone's own "prior" replaces the solver's for that bone: strong, it keeps the bone near rom's
// pose (up to the frames where its own marker looks wrong and the prior holds the last fit);
// faint, it lets the bone follow the markers while the solver's prior holds the others.
TEST_CASE("face fit: a bone's own prior replaces the solver's for that bone") {
  const Mouth mouth;
  const Performance perf = perform(mouth, 120);
  Built rom, fit, held, free;
  build(mouth, "rom", rom);
  build(mouth, "solve", fit);
  build_with_own_prior(mouth, 1000.0, held);
  build_with_own_prior(mouth, 0.00002, free);
  const Solved by_rom = solve_all(mouth, rom, perf);
  Errors fit_own, fit_others, held_own, held_others, free_own, free_others;
  off_rom(mouth, fit, perf, by_rom, 0.001f, fit_own, fit_others);
  off_rom(mouth, held, perf, by_rom, 0.001f, held_own, held_others);
  off_rom(mouth, free, perf, by_rom, 1000.0f, free_own, free_others);
  INFO("bone " << mouth.skeleton.names[mouth.driven[2]] << " from rom's pose (RMS): solve "
               << 100 * fit_own.rms() << " %, its own prior 1000: " << 100 * held_own.rms()
               << " %; the solver's prior 1000 and its own 0.00002: " << 100 * free_own.rms()
               << " % (the other bones " << 100 * free_others.rms() << " %)");
  CHECK(fit_own.rms() > 0.10);                     // the solve moves it off rom's pose (24.7 %)
  CHECK(held_own.rms() < 0.25 * fit_own.rms());    // its own strong prior holds it (3.2 %)
  CHECK(free_others.rms() < 0.5 * fit_others.rms());  // the solver's strong prior holds the rest
  CHECK(free_own.rms() > 3.0 * free_others.rms());    // (16 -> 6.5 %), not the one with its own
                                                      // faint prior (35.9 %)
}
