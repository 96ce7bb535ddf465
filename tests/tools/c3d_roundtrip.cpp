// The C3D writer through the reader: C3D -> C3D is bit-exact, TRC -> C3D -> TRC keeps the TRC's
// decimals, missing samples stay missing (and (0, 0, 0) is missing unless kept), labels past 255
// points, frames past 65,535, descriptions, units, frame numbers and times come back, and the
// .take path of save_take / load_take keeps the floats.
#include <catch2/catch.hpp>

#include <romface/romface.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "c3d.h"
#include "run_process.h"
#include "sample_data.h"
#include "synthetic_face.h"
#include "take_io.h"
#include "temp_dir.h"
#include "trc.h"

using romface::tools::C3dInfo;
using romface::tools::C3dReadOptions;
using romface::tools::C3dWriteOptions;
using romface::tools::LengthUnit;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::kSampleJawTrc;

namespace {

const romface_test::TempDir kTemp("c3d_roundtrip");
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string c3d_bytes(const Take& take, const C3dWriteOptions& options = {}) {
  std::string bytes, error;
  const bool ok = romface::tools::format_c3d(take, bytes, error, options);
  INFO(error);
  REQUIRE(ok);
  return bytes;
}

Take read_c3d(const std::string& bytes, const C3dReadOptions& options = {}, C3dInfo* info = nullptr) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::parse_c3d(bytes.data(), bytes.size(), "mem.c3d", take, error, options, info);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

Take load_trc_file(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_trc(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

// Every coordinate of `got` is the float nearest `want`'s (NaN where `want` misses a sample).
void check_float_positions(const Take& want, const Take& got) {
  REQUIRE(got.frame_count() == want.frame_count());
  REQUIRE(got.marker_count() == want.marker_count());
  std::size_t wrong = 0;
  for (std::size_t f = 0; f < want.frame_count(); ++f)
    for (std::size_t m = 0; m < want.marker_count(); ++m) {
      const bool present = want.present(f, m);
      if (got.present(f, m) != present) {
        ++wrong;
        continue;
      }
      if (!present) {
        const double* p = got.position(f, m);
        wrong += std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2]) ? 0 : 1;
        continue;
      }
      for (int c = 0; c < 3; ++c)
        wrong += got.position(f, m)[c] == static_cast<double>(static_cast<float>(want.position(f, m)[c])) ? 0 : 1;
    }
  CHECK(wrong == 0);
}

}  // namespace

TEST_CASE("C3D round trip: write, read, write again gives the same bytes, the same floats") {
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 3, 100, 12);  // a gap
  face.take.position(200, 7)[2] = kNaN;          // one coordinate: the whole sample is missing
  face.take.marker_descriptions.assign(face.take.marker_count(), "");
  face.take.marker_descriptions[4] = "left forehead";
  const std::string first = c3d_bytes(face.take);
  C3dInfo info;
  const Take read = read_c3d(first, {}, &info);
  CHECK(info.processor == C3dInfo::Processor::intel);
  CHECK(info.float_storage);
  CHECK(info.point_scale < 0.0);
  CHECK(read.warnings.empty());
  CHECK(read.marker_names == face.take.marker_names);
  CHECK(read.marker_descriptions == face.take.marker_descriptions);
  CHECK(read.data_rate_hz == face.take.data_rate_hz);
  CHECK(read.units == LengthUnit::millimetres);
  CHECK(read.frame_numbers == face.take.frame_numbers);
  const std::uint32_t v = romface_version();
  CHECK(read.system == "romface, romface " + std::to_string(v >> 16) + "." + std::to_string((v >> 8) & 0xff) +
                           "." + std::to_string(v & 0xff));
  for (std::size_t f = 0; f < read.frame_count(); ++f)
    REQUIRE(read.times[f] == static_cast<double>(read.frame_numbers[f] - 1) / read.data_rate_hz);
  check_float_positions(face.take, read);
  CHECK_FALSE(read.present(200, 7));
  CHECK_FALSE(read.present(105, 3));
  // Bit-exact: the read take writes the same file, and reads to the same doubles.
  const std::string second = c3d_bytes(read);
  CHECK(second == first);
  const Take again = read_c3d(second);
  CHECK(again.positions.size() == read.positions.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < read.positions.size(); ++i) {
    const double a = read.positions[i], b = again.positions[i];
    different += (a == b || (std::isnan(a) && std::isnan(b))) ? 0 : 1;
  }
  CHECK(different == 0);
}

TEST_CASE("C3D round trip: the AnimFace TRC to C3D and back keeps its 4 decimals") {
  const Take trc = load_trc_file(kSampleJawTrc);
  const Take c3d = read_c3d(c3d_bytes(trc));
  check_float_positions(trc, c3d);
  CHECK(c3d.frame_numbers == trc.frame_numbers);
  CHECK(c3d.marker_names == trc.marker_names);
  CHECK(c3d.data_rate_hz == 60.0);
  // The TRC's times have 5 decimals; the C3D's are (frame - 1) / rate.
  for (std::size_t f = 0; f < trc.frame_count(); ++f) REQUIRE(std::abs(c3d.times[f] - trc.times[f]) <= 0.5e-5);
  // Within half a unit of the TRC's 4th decimal, so written with 4 decimals the rows read the same.
  double worst = 0.0;
  for (std::size_t i = 0; i < trc.positions.size(); ++i) worst = std::max(worst, std::abs(c3d.positions[i] - trc.positions[i]));
  CHECK(worst < 0.5e-4);
  romface::tools::TrcWriteOptions four;
  four.decimals = 4;
  Take trc_times = c3d;
  trc_times.times = trc.times;  // compare the positions, not the Time column
  trc_times.source_name = trc.source_name;
  Take original = trc;
  CHECK(romface::tools::format_trc(trc_times, four) == romface::tools::format_trc(original, four));
}

TEST_CASE("C3D round trip: exact (0, 0, 0) reads back missing unless kept, NaN always missing") {
  Take take;
  take.data_rate_hz = 100.0;
  take.resize(3, 2);
  take.marker_names = {"A", "B"};
  for (std::size_t f = 0; f < 3; ++f) {
    take.frame_numbers[f] = static_cast<long>(f) + 1;
    take.times[f] = static_cast<double>(f) / 100.0;
    for (std::size_t m = 0; m < 2; ++m)
      for (int c = 0; c < 3; ++c) take.position(f, m)[c] = 1.5 + static_cast<double>(f + m + static_cast<std::size_t>(c));
  }
  take.position(1, 0)[0] = take.position(1, 0)[1] = take.position(1, 0)[2] = 0.0;
  take.position(2, 1)[0] = kNaN;
  const std::string bytes = c3d_bytes(take);
  const Take by_default = read_c3d(bytes);
  CHECK_FALSE(by_default.present(1, 0));
  CHECK_FALSE(by_default.present(2, 1));
  CHECK(by_default.present(0, 0));
  C3dReadOptions keep;
  keep.origin_is_missing = false;
  const Take kept = read_c3d(bytes, keep);
  CHECK(kept.present(1, 0));
  CHECK(kept.position(1, 0)[1] == 0.0);
  CHECK_FALSE(kept.present(2, 1));  // the writer's residual -1: missing whatever the option
}

TEST_CASE("C3D round trip: 300 points (LABELS2), 70,000 frames (TRIAL), a late first frame, cm") {
  Take wide;
  wide.data_rate_hz = 250.0;
  wide.units = LengthUnit::centimetres;
  wide.resize(3, 300);
  for (std::size_t m = 0; m < 300; ++m) wide.marker_names[m] = "Marker_" + std::to_string(m);
  for (std::size_t f = 0; f < 3; ++f) {
    wide.frame_numbers[f] = 11 + static_cast<long>(f);
    for (std::size_t m = 0; m < 300; ++m)
      for (int c = 0; c < 3; ++c) wide.position(f, m)[c] = 0.1 * static_cast<double>(m) + static_cast<double>(c) - 7.0;
  }
  const Take wide_read = read_c3d(c3d_bytes(wide));
  CHECK(wide_read.marker_names == wide.marker_names);
  CHECK(wide_read.units == LengthUnit::centimetres);
  CHECK(wide_read.frame_numbers == wide.frame_numbers);
  CHECK(wide_read.times[0] == 10.0 / 250.0);
  check_float_positions(wide, wide_read);

  Take is_long;
  is_long.data_rate_hz = 1000.0;
  is_long.resize(70000, 2);
  is_long.marker_names = {"P", "Q"};
  for (std::size_t f = 0; f < 70000; ++f) {
    is_long.frame_numbers[f] = static_cast<long>(f) + 1;
    for (int c = 0; c < 3; ++c) {
      is_long.position(f, 0)[c] = std::sin(0.001 * static_cast<double>(f) + c);
      is_long.position(f, 1)[c] = f % 1000 == 0 ? kNaN : std::cos(0.002 * static_cast<double>(f) - c);
    }
  }
  C3dWriteOptions late;
  late.first_frame = 100000;
  C3dInfo info;
  const Take long_read = read_c3d(c3d_bytes(is_long, late), {}, &info);
  CHECK(long_read.frame_count() == 70000);
  CHECK(long_read.frame_numbers.front() == 100000);
  CHECK(long_read.frame_numbers.back() == 169999);
  CHECK(info.first_frame == 100000);
  CHECK(long_read.warnings.empty());
  Take renumbered = is_long;
  for (std::size_t f = 0; f < 70000; ++f) renumbered.frame_numbers[f] = 100000 + static_cast<long>(f);
  check_float_positions(renumbered, long_read);
}

TEST_CASE("take_io: save_take by extension and load_take by content keep every float") {
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 5, 50, 7);
  for (const char* name : {"face.c3d", "face.take", "face.C3D"}) {
    INFO(name);
    const std::string path = kTemp.file(name);
    TakeError error;
    REQUIRE(romface::tools::save_take(path, face.take, error));
    Take read;
    const bool ok = romface::tools::load_take(path, read, error);
    INFO(error.to_string());
    REQUIRE(ok);
    CHECK(read.format == (std::string(name) == "face.take" ? romface::tools::TakeFormat::baked
                                                           : romface::tools::TakeFormat::c3d));
    CHECK(read.marker_names == face.take.marker_names);
    check_float_positions(face.take, read);
    CHECK_FALSE(read.present(52, 5));
    for (std::size_t f = 0; f < read.frame_count(); ++f)
      REQUIRE(std::abs(read.times[f] - face.take.times[f]) < 1e-9);
  }
}
