// TRC writing: round trips through save_trc/load_trc, atomic replace, I/O errors.
#include <catch2/catch.hpp>

#include "no_temp_files.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "parallel.h"
#include "trc.h"

using romface::tools::Take;
using romface::tools::TakeError;
using romface::tools::TrcWriteOptions;

namespace {

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_trc(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

void require_same_layout(const Take& a, const Take& b) {
  REQUIRE(a.frame_count() == b.frame_count());
  REQUIRE(a.marker_count() == b.marker_count());
  CHECK(a.marker_names == b.marker_names);
  CHECK(a.frame_numbers == b.frame_numbers);
  CHECK(a.times == b.times);
  CHECK(a.data_rate_hz == b.data_rate_hz);
  CHECK(a.units == b.units);
  CHECK(a.source_name == b.source_name);
}

}  // namespace

TEST_CASE("round trip with shortest round-trip numbers is exact, missing stays missing") {
  const std::string tmp = std::string(ROMFACE_TEST_TMP_DIR) + "/roundtrip_exact.trc";
  for (const char* name : {"dataWithNaNsWithSpaces.trc", "exampleFormat.trc", "std_walking2_markers.trc"}) {
    INFO(name);
    const Take original = load(std::string(ROMFACE_TEST_DATA_DIR) + "/trc-variants/" + name);
    TakeError error;
    TrcWriteOptions options;
    options.decimals = -1;
    REQUIRE(romface::tools::save_trc(tmp, original, error, options));
    const Take back = load(tmp);
    require_same_layout(original, back);
    REQUIRE(back.positions.size() == original.positions.size());
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < original.positions.size(); ++i) {
      const double a = original.positions[i], b = back.positions[i];
      if (std::isnan(a) != std::isnan(b) || (!std::isnan(a) && a != b)) ++mismatches;
    }
    CHECK(mismatches == 0);
    CHECK(back.warnings.size() == original.warnings.size());  // std_walking2's Time column vs DataRate
    CHECK(romface_test::no_temp_files_of(tmp));
  }
}

TEST_CASE("round trip with 6 decimals and NaN for missing") {
  const std::string tmp = std::string(ROMFACE_TEST_TMP_DIR) + "/roundtrip_6.trc";
  const Take original = load(std::string(ROMFACE_TEST_DATA_DIR) + "/trc-variants/dataWithEformat.trc");
  Take edited = original;
  edited.position(2, 3)[1] = std::nan("");
  edited.position(0, 0)[0] = 1.0 / 3.0;
  TakeError error;
  TrcWriteOptions options;
  options.missing_as_nan = true;
  REQUIRE(romface::tools::save_trc(tmp, edited, error, options));
  // Overwrite an existing file: the rename replaces it.
  REQUIRE(romface::tools::save_trc(tmp, edited, error, options));
  const Take back = load(tmp);
  require_same_layout(edited, back);
  CHECK(std::isnan(back.position(2, 3)[1]));
  CHECK(back.position(0, 0)[0] == Approx(1.0 / 3.0).margin(5e-7));
  CHECK(back.position(0, 0)[0] == 0.333333);
  CHECK(back.position(4, 13)[0] == original.position(4, 13)[0]);
}

TEST_CASE("format_trc writes the standard header") {
  Take take;
  take.marker_names = {"Chin", "Nose"};
  take.data_rate_hz = 60.0;
  take.frame_numbers = {1, 2};
  take.times = {0.0, 1.0 / 60.0};
  take.positions = {1, 2, 3, 4, 5, 6, 7, 8, 9, std::nan(""), 11, 12};
  const std::string text = romface::tools::format_trc(take);
  CHECK(text ==
        "PathFileType\t4\t(X/Y/Z)\t\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
        "60\t60\t2\t2\tmm\t60\t1\t2\n"
        "Frame#\tTime\tChin\t\t\tNose\t\t\n"
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
        "\n"
        "1\t0\t1.000000\t2.000000\t3.000000\t4.000000\t5.000000\t6.000000\n"
        "2\t0.016666666666666666\t7.000000\t8.000000\t9.000000\t\t11.000000\t12.000000\n");
}

TEST_CASE("save_trc into a missing directory fails cleanly") {
  Take take;
  take.marker_names = {"A"};
  take.data_rate_hz = 60.0;
  take.frame_numbers = {1};
  take.times = {0.0};
  take.positions = {1, 2, 3};
  TakeError error;
  REQUIRE_FALSE(romface::tools::save_trc("/nonexistent/dir/out.trc", take, error));
  CHECK(error.file == "/nonexistent/dir/out.trc");
  CHECK_THAT(error.message, Catch::StartsWith("cannot create /nonexistent/dir/out.trc.tmp"));
}

TEST_CASE("write_trc: the same bytes in pieces on a pool as in one string, huge values fixed") {
  Take take;
  take.source_name = "pieces.trc";
  take.data_rate_hz = 120.0;
  const std::size_t frames = 2000, markers = 3;  // several rounds of 256-row pieces
  take.resize(frames, markers);
  take.marker_names = {"A", "B", "C"};
  for (std::size_t f = 0; f < frames; ++f) {
    take.frame_numbers[f] = static_cast<long>(f) + 1;
    take.times[f] = static_cast<double>(f) / 120.0;
    for (std::size_t c = 0; c < markers * 3; ++c)
      take.positions[f * markers * 3 + c] =
          (f % 97 == 3 && c == 4) ? std::nan("") : std::sin(static_cast<double>(f * 9 + c)) * 123.456789;
  }
  take.positions[5 * markers * 3 + 1] = 1e300;  // fixed: 301 digits and 6 decimals
  const std::string whole = romface::tools::format_trc(take);
  romface::tools::Parallel pool(3);
  std::string pieces;
  std::size_t calls = 0;
  REQUIRE(romface::tools::write_trc(take, TrcWriteOptions{}, [&](const void* bytes, std::size_t size) {
    pieces.append(static_cast<const char*>(bytes), size);
    ++calls;
    return true;
  }, &pool));
  CHECK(calls > 3);
  CHECK(pieces == whole);
  // The huge sample's field: its 301 integer digits (the double's exact value) and 6 decimals.
  const std::size_t huge = whole.find("\t100000000000000005");
  REQUIRE(huge != std::string::npos);
  const std::size_t huge_end = whole.find('\t', huge + 1);
  CHECK(huge_end - huge - 1 == 301 + 1 + 6);
  CHECK(whole.compare(huge_end - 7, 7, ".000000") == 0);
  // A sink that fails stops the writer.
  CHECK_FALSE(romface::tools::write_trc(take, TrcWriteOptions{},
                                        [](const void*, std::size_t) { return false; }));
  // Missing samples as "NaN" when asked.
  TrcWriteOptions nan_options;
  nan_options.missing_as_nan = true;
  CHECK(romface::tools::format_trc(take, nan_options).find("\tNaN\t") != std::string::npos);
}

TEST_CASE("times_from_zero and metres_per_unit: the rules the viewer and bake share") {
  Take take;
  take.resize(3, 1);
  take.times = {10.0, 10.5, 10.5};  // does not decrease, but does not increase strictly
  auto times = romface::tools::times_from_zero(take, 4.0, false);
  CHECK(times == std::vector<double>{0.0, 0.5, 0.5});
  times = romface::tools::times_from_zero(take, 4.0, true);  // glTF keys: frame / rate
  CHECK(times == std::vector<double>{0.0, 0.25, 0.5});
  take.times = {1.0, 0.5, 2.0};  // decreases: frame / rate for both
  CHECK(romface::tools::times_from_zero(take, 2.0, false) == std::vector<double>{0.0, 0.5, 1.0});
  take.times = {1.0, std::nan(""), 2.0};
  CHECK(romface::tools::times_from_zero(take, 2.0, false) == std::vector<double>{0.0, 0.5, 1.0});
  CHECK(romface::tools::metres_per_unit("mm") == 0.001);
  CHECK(romface::tools::metres_per_unit("cm") == 0.01);
  CHECK(romface::tools::metres_per_unit("m") == 1.0);
  CHECK(romface::tools::metres_per_unit(romface::tools::LengthUnit::centimetres) == 0.01);
  CHECK_FALSE(romface::tools::metres_per_unit("furlongs").has_value());
  CHECK_FALSE(romface::tools::metres_per_unit("").has_value());
}
