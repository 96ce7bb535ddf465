// The shared math the tools and the solver both use, against scipy/numpy reference vectors:
// least-squares rigid fit (rigid_fit_kabsch.json) and one axis of the ROM map (rom_mapping.json).
#include <catch2/catch.hpp>
#include <vector>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "romface/romface.h"

using nlohmann::json;

namespace {
json load_reference(const char* name) {
  std::ifstream in(std::string(ROMFACE_TEST_DATA_DIR) + "/reference/" + name);
  REQUIRE(in.good());
  return json::parse(in);
}
std::vector<double> points(const json& values) {
  std::vector<double> out;
  for (const json& v : values)
    out.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
  return out;
}
// Angle between two unit quaternions (radians).
double quat_angle(const double* a, const double* b) {
  double dot = std::fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  if (dot > 1.0) dot = 1.0;
  return 2.0 * std::acos(dot);
}
}  // namespace

TEST_CASE("rigid fit matches the reference Kabsch fits", "[math][rigid]") {
  const json ref = load_reference("rigid_fit_kabsch.json");
  REQUIRE(ref["cases"].size() >= 4);
  for (const json& c : ref["cases"]) {
    INFO("case " << c["name"].get<std::string>());
    const std::vector<double> current = points(c["current"]);
    const std::vector<double> reference = points(c["reference"]);
    romface_rigid fit;
    REQUIRE(romface_rigid_fit(current.data(), reference.data(), current.size() / 3, &fit) ==
            ROMFACE_OK);
    const std::vector<double> q = c["rotation_quat_xyzw"].get<std::vector<double>>();
    const std::vector<double> t = c["translation"].get<std::vector<double>>();
    CHECK(quat_angle(fit.rotation, q.data()) < 1e-6);
    for (int k = 0; k < 3; ++k) CHECK(std::fabs(fit.translation[k] - t[size_t(k)]) < 1e-5);
    CHECK(fit.rms == Approx(c["rms_residual"].get<double>()).margin(1e-6));
    size_t present = 0;
    for (size_t i = 0; i < current.size() / 3; ++i)
      if (std::isfinite(current[3 * i])) ++present;
    CHECK(fit.points_used == present);
    // Applying the fit moves the current points onto the reference (within the residual).
    std::vector<double> moved(current.size());
    romface_rigid_apply(&fit, current.data(), moved.data(), current.size() / 3);
    for (size_t i = 0; i < current.size(); ++i) {
      if (!std::isfinite(current[i])) {
        CHECK(std::isnan(moved[i]));
        continue;
      }
      CHECK(std::fabs(moved[i] - reference[i]) < 3.0 * c["rms_residual"].get<double>() + 1e-9);
    }
  }
}

TEST_CASE("rigid fit refuses too few or collinear points", "[math][rigid]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  romface_rigid fit;
  const double two_ref[] = {0, 0, 0, 1, 0, 0, nan, nan, nan};
  const double two_cur[] = {0, 0, 0, 1, 0, 0, 5, 5, 5};
  CHECK(romface_rigid_fit(two_cur, two_ref, 3, &fit) == ROMFACE_ERROR_DEGENERATE);
  CHECK(fit.points_used == 2);
  CHECK(fit.rotation[3] == 1.0);
  const double line[] = {0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3};
  CHECK(romface_rigid_fit(line, line, 4, &fit) == ROMFACE_ERROR_DEGENERATE);
  CHECK(romface_rigid_fit(nullptr, line, 4, &fit) == ROMFACE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("rigid fit refuses more than 64 points instead of fitting the first 64",
          "[math][rigid]") {
  // 65 points on a circle, the 65th far off: a fit of the first 64 would be exact (rms 0).
  std::vector<double> points;
  for (int i = 0; i < 65; ++i) {
    const double a = 0.1 * double(i);
    points.insert(points.end(), {std::cos(a) * 10.0, std::sin(a) * 10.0, double(i % 3)});
  }
  std::vector<double> reference = points;
  reference[3 * 64] += 100.0;
  romface_rigid fit;
  CHECK(romface_rigid_fit(points.data(), reference.data(), 65, &fit) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(fit.points_used == 0);
  CHECK(fit.rotation[3] == 1.0);
  CHECK(fit.translation[0] == 0.0);
  // 64 points: the largest fit there is, exact.
  REQUIRE(romface_rigid_fit(points.data(), points.data(), 64, &fit) == ROMFACE_OK);
  CHECK(fit.points_used == 64);
  CHECK(fit.rms < 1e-9);
}

TEST_CASE("rigid fit recovers a known 90 degree turn exactly", "[math][rigid]") {
  // current = R^-1 (reference - t) with R = 90 degrees about z, t = (10, -2, 3).
  const double reference[] = {1, 0, 0, 0, 2, 0, 0, 0, 3, 1, 1, 1};
  double current[12];
  for (int i = 0; i < 4; ++i) {
    const double x = reference[3 * i] - 10, y = reference[3 * i + 1] + 2,
                 z = reference[3 * i + 2] - 3;
    current[3 * i] = y;  // R^-1 (x, y, z) = (y, -x, z)
    current[3 * i + 1] = -x;
    current[3 * i + 2] = z;
  }
  romface_rigid fit;
  REQUIRE(romface_rigid_fit(current, reference, 4, &fit) == ROMFACE_OK);
  const double expected[4] = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  CHECK(quat_angle(fit.rotation, expected) < 1e-9);
  CHECK(fit.translation[0] == Approx(10).margin(1e-9));
  CHECK(fit.translation[1] == Approx(-2).margin(1e-9));
  CHECK(fit.translation[2] == Approx(3).margin(1e-9));
  CHECK(fit.rms < 1e-9);
}

TEST_CASE("ROM map matches the reference, rest-anchored and thesis", "[math][rom]") {
  const json ref = load_reference("rom_mapping.json");
  REQUIRE(ref["cases"].size() >= 3);
  for (const json& c : ref["cases"]) {
    const double mmin = c["marker_min"], mrest = c["marker_rest"], mmax = c["marker_max"];
    const double bmin = c["bone_min"], brest = c["bone_rest"], bmax = c["bone_max"];
    const std::vector<double> marker = c["marker"].get<std::vector<double>>();
    const std::vector<double> anchored = c["rest_anchored"].get<std::vector<double>>();
    const std::vector<double> thesis = c["thesis"].get<std::vector<double>>();
    for (size_t i = 0; i < marker.size(); ++i) {
      INFO("marker " << marker[i] << " range " << mmin << " " << mrest << " " << mmax);
      CHECK(std::fabs(romface_rom_map(ROMFACE_METHOD_ROM, marker[i], mmin, mrest, mmax, bmin,
                                      brest, bmax) - anchored[i]) < 1e-9);
      CHECK(std::fabs(romface_rom_map(ROMFACE_METHOD_ROM_THESIS, marker[i], mmin, mrest, mmax,
                                      bmin, brest, bmax) - thesis[i]) < 1e-9);
    }
    // The rest-anchored map puts rest on rest exactly; the thesis' formula generally does not.
    CHECK(romface_rom_map(ROMFACE_METHOD_ROM, mrest, mmin, mrest, mmax, bmin, brest, bmax) ==
          brest);
  }
}

TEST_CASE("ROM map never returns NaN", "[math][rom]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(romface_rom_map(ROMFACE_METHOD_ROM, nan, 0, 1, 2, 0, 1, 2) == 1.0);
  CHECK(romface_rom_map(ROMFACE_METHOD_ROM, 1e300, 0, 1, 2, 0, 1, 2) == 2.0);
  CHECK(romface_rom_map(ROMFACE_METHOD_ROM, -1e300, 0, 1, 2, 0, 1, 2) == 0.0);
  CHECK(romface_rom_map(ROMFACE_METHOD_ROM_THESIS, 5, 1, 1, 1, 0, 0.5, 2) == 0.5);
}
