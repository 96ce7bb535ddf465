// C3D reading of files built byte by byte from the format guide (tests/support/c3d_builder.h,
// independent of romface's writer): what the real set does not hold, such as more than 255
// points (LABELS2), more than 65,535 frames (TRIAL:ACTUAL_START_FIELD/END_FIELD), POINT:FRAMES
// past 32,767 read as unsigned, big-endian int16, and the load/parse equality on them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "c3d.h"
#include "c3d_builder.h"
#include "temp_dir.h"

using romface::tools::C3dInfo;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::C3dBuilder;

namespace {

Take parse(const std::vector<unsigned char>& bytes, C3dInfo* info = nullptr) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::parse_c3d(bytes.data(), bytes.size(), "built.c3d", take, error, {}, info);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

Take load(const std::vector<unsigned char>& bytes, const std::string& name) {
  const romface_test::TempDir dir("c3d_synthetic");
  const std::string path = dir.file(name);
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_c3d(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  std::remove(path.c_str());
  return take;
}

bool same(const Take& a, const Take& b) {
  if (a.positions.size() != b.positions.size() || a.marker_names != b.marker_names) return false;
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    const double x = a.positions[i], y = b.positions[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("more than 255 points: labels from LABELS, LABELS2 and LABELS3") {
  C3dBuilder b;
  b.points = 600;
  b.frames = 3;
  for (std::size_t i = 0; i < b.points; ++i) b.labels.push_back("M" + std::to_string(i));
  const std::vector<unsigned char> bytes = b.build();
  const Take take = parse(bytes);
  REQUIRE(take.marker_count() == 600);
  CHECK(take.marker_names[0] == "M0");
  CHECK(take.marker_names[254] == "M254");
  CHECK(take.marker_names[255] == "M255");  // first of LABELS2
  CHECK(take.marker_names[599] == "M599");  // LABELS3
  CHECK(take.position(2, 599)[0] == 2.25);
  CHECK(take.position(2, 599)[1] == 599.5);
  CHECK(take.warnings.empty());
  CHECK(same(take, load(bytes, "labels.c3d")));
}

TEST_CASE("more than 65,535 frames: TRIAL:ACTUAL_START_FIELD/END_FIELD give the count") {
  C3dBuilder b;
  b.points = 2;
  b.frames = 70000;
  b.first_frame = 5;
  b.trial_fields = true;
  const std::vector<unsigned char> bytes = b.build();
  C3dInfo info;
  const Take take = parse(bytes, &info);
  CHECK(info.declared_frames == 70000);
  REQUIRE(take.frame_count() == 70000);
  CHECK(take.frame_numbers.front() == 5);
  CHECK(take.frame_numbers.back() == 70004);
  CHECK(take.position(69999, 1)[0] == 69999.25);
  CHECK(take.times.back() == Approx(70003.0 / 60.0));
  CHECK(take.warnings.empty());
  CHECK(same(take, load(bytes, "long.c3d")));  // read in chunks: the same
}

TEST_CASE("POINT:FRAMES past 32,767 is unsigned, header/parameter disagreements are warned") {
  C3dBuilder b;
  b.points = 1;
  b.frames = 40000;  // POINT:FRAMES 40000 stored as int16 -25536
  Take take = parse(b.build());
  CHECK(take.frame_count() == 40000);
  CHECK(take.warnings.empty());
  // The header says 10 frames, POINT:FRAMES 40,000, the data holds 40,000: the header's count.
  b.header_frames_override = 10;
  take = parse(b.build());
  CHECK(take.frame_count() == 10);
  REQUIRE(take.warnings.size() == 1);
  CHECK(take.warnings[0] ==
        "built.c3d: POINT:FRAMES is 40000 but the header's frames 1..10 are 10; the header's count is used");
}

TEST_CASE("big-endian int16 with analog words between frames, missing by residual") {
  C3dBuilder b;
  b.big_endian = true;
  b.float_storage = false;
  b.scale = 0.05f;
  b.points = 3;
  b.frames = 20;
  b.analog_words = 7;
  b.sample = [](std::size_t f, std::size_t p, float out[4]) {
    out[0] = 100.0f + float(f);
    out[1] = -50.0f * float(p);
    out[2] = 12.5f;
    out[3] = (f == 4 && p == 1) ? -1.0f : 3.0f;
  };
  C3dInfo info;
  const std::vector<unsigned char> bytes = b.build();
  const Take take = parse(bytes, &info);
  CHECK(info.processor == C3dInfo::Processor::mips);
  CHECK_FALSE(info.float_storage);
  CHECK(info.analog_words_per_frame == 7);
  REQUIRE(take.frame_count() == 20);
  CHECK(take.position(19, 2)[0] == Approx(119.0).margin(0.05));
  CHECK(take.position(19, 2)[1] == Approx(-100.0).margin(0.05));
  CHECK(take.position(19, 2)[2] == Approx(12.5).margin(0.05));
  CHECK_FALSE(take.present(4, 1));
  CHECK(take.present(4, 0));
  CHECK(take.present(5, 1));
  CHECK(same(take, load(bytes, "mips.c3d")));
}

TEST_CASE("units cm and m, unknown units warned and read as mm") {
  C3dBuilder b;
  b.units = "cm";
  CHECK(parse(b.build()).units == romface::tools::LengthUnit::centimetres);
  b.units = "m ";
  CHECK(parse(b.build()).units == romface::tools::LengthUnit::metres);
  b.units = "in";
  const Take take = parse(b.build());
  CHECK(take.units == romface::tools::LengthUnit::millimetres);
  REQUIRE(take.warnings.size() == 1);
  CHECK(take.warnings[0] == "built.c3d: POINT:UNITS \"in\" is not mm, cm or m; read as mm");
}

TEST_CASE("scan_c3d visits every frame once, in order, with the positions load_c3d keeps") {
  C3dBuilder b;
  b.points = 5;
  b.frames = 100000;  // several chunks
  b.trial_fields = true;
  b.sample = [](std::size_t f, std::size_t p, float out[4]) {
    out[0] = float(f % 1000);
    out[1] = float(p);
    out[2] = 1.0f;
    out[3] = (f % 7 == 0 && p == 2) ? -1.0f : 0.0f;
  };
  const std::vector<unsigned char> bytes = b.build();
  const romface_test::TempDir dir("c3d_synthetic");
  const std::string path = dir.file("scan.c3d");
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  Take loaded, scanned;
  TakeError error;
  REQUIRE(romface::tools::load_c3d(path, loaded, error));
  std::size_t next = 0, calls = 0, mismatches = 0;
  const bool ok = romface::tools::scan_c3d(
      path, scanned, error, [&](std::size_t first, std::size_t count, const double* positions) {
        ++calls;
        if (first != next) ++mismatches;
        for (std::size_t i = 0; i < count * 5 * 3; ++i) {
          const double a = positions[i], c = loaded.positions[first * 15 + i];
          if (!(a == c || (std::isnan(a) && std::isnan(c)))) ++mismatches;
        }
        next = first + count;
        return true;
      });
  INFO(error.to_string());
  REQUIRE(ok);
  CHECK(next == 100000);
  CHECK(calls > 1);
  CHECK(mismatches == 0);
  CHECK(scanned.positions.empty());
  CHECK(scanned.frame_count() == 100000);
  CHECK(scanned.marker_names == loaded.marker_names);
  // A visitor that says stop.
  CHECK_FALSE(romface::tools::scan_c3d(path, scanned, error,
                                      [](std::size_t, std::size_t, const double*) { return false; }));
  CHECK(error.to_string() == path + ": reading stopped at frame 1");
  std::remove(path.c_str());
}

TEST_CASE("a damaged label array (zero width, 255^6 strings) is ignored, not allocated (found by fuzzing)") {
  std::vector<unsigned char> b(2048, 0);
  b[0] = 2;
  b[1] = 0x50;
  b[2] = 1;                                       // 1 point
  b[6] = 1;                                       // first frame 1
  b[8] = 1;                                       // last frame 1
  const float scale = -1.0f, rate = 60.0f;
  std::memcpy(&b[12], &scale, 4);
  b[16] = 4;                                      // data at block 4
  std::memcpy(&b[20], &rate, 4);
  std::size_t at = 512;
  for (int c : {1, 0x50, 2, 84}) b[at++] = static_cast<unsigned char>(c);
  const auto put = [&](std::initializer_list<int> bytes) {
    for (int c : bytes) b[at++] = static_cast<unsigned char>(c & 0xFF);
  };
  put({5, -1, 'P', 'O', 'I', 'N', 'T', 3, 0, 0});                                       // group 1
  put({6, 1, 'L', 'A', 'B', 'E', 'L', 'S', 12, 0, -1, 7, 0, 255, 255, 255, 255, 255, 255, 0});
  put({4, 1, 'U', 'S', 'E', 'D', 0, 0, 2, 0, 1, 0, 0});                                  // the last
  const float point[4] = {1.5f, 2.5f, 3.5f, 0.0f};
  std::memcpy(&b[1536], point, sizeof point);
  const Take take = parse(b);
  REQUIRE(take.marker_count() == 1);
  CHECK(take.marker_names[0] == "Point1");
  CHECK(take.position(0, 0)[2] == 3.5);
}

TEST_CASE("header and POINT:RATE disagree: POINT:RATE is used, with a warning naming both") {
  C3dBuilder b;
  b.rate = 60.0f;
  std::vector<unsigned char> bytes = b.build();
  const float header_rate = 50.0f;
  std::memcpy(&bytes[20], &header_rate, 4);  // header words 11-12
  const Take take = parse(bytes);
  CHECK(take.data_rate_hz == 60.0);
  REQUIRE(take.warnings.size() == 1);
  CHECK(take.warnings[0] == "built.c3d: POINT:RATE is 60 Hz but the header says 50 Hz; POINT:RATE is used");
}

namespace {

// The byte offset of `needle` in `bytes` (it must be there).
std::size_t offset_of(const std::vector<unsigned char>& bytes, const std::string& needle) {
  const auto at = std::search(bytes.begin(), bytes.end(), needle.begin(), needle.end());
  REQUIRE(at != bytes.end());
  return static_cast<std::size_t>(at - bytes.begin());
}

TakeError parse_failure(const std::vector<unsigned char>& bytes) {
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::parse_c3d(bytes.data(), bytes.size(), "built.c3d", take, error));
  return error;
}

}  // namespace

TEST_CASE("a NUL byte inside a label is refused naming the parameter, NUL padding is fine") {
  C3dBuilder b;
  b.points = 300;
  b.labels.assign(300, std::string());
  for (std::size_t i = 0; i < 300; ++i) b.labels[i] = "M" + std::to_string(i);
  b.labels[1] = std::string("Chin\0\0\0\0", 8);  // padded with NULs: "Chin"
  Take take = parse(b.build());
  CHECK(take.marker_names[1] == "Chin");
  b.labels[1] = std::string("LE\0ye", 5);
  std::vector<unsigned char> bytes = b.build();
  CHECK(parse_failure(bytes).to_string() ==
        "built.c3d: POINT:LABELS entry 2 (point 2) is \"LE\\x00ye   \": a NUL byte inside a label "
        "(byte " + std::to_string(offset_of(bytes, std::string("LE\0ye", 5)) + 2) + ")");
  b.labels[1] = "M1";
  b.labels[299] = std::string("\0M299", 5);  // in LABELS2: its 45th entry
  bytes = b.build();
  CHECK(parse_failure(bytes).to_string() ==
        "built.c3d: POINT:LABELS2 entry 45 (point 300) is \"\\x00M299   \": a NUL byte inside a label "
        "(byte " + std::to_string(offset_of(bytes, std::string("\0M299", 5))) + ")");
}

TEST_CASE("12000 subjects are found in O(n log n) and listed shortly") {
  // A subject per point (as many as a 255-block parameter section holds): finding them was
  // quadratic in the labels.
  C3dBuilder b;
  b.points = 12000;
  for (std::size_t i = 0; i < b.points; ++i) b.labels.push_back("S" + std::to_string(i) + ":M");
  C3dInfo info;
  const Take take = parse(b.build(), &info);
  CHECK(info.subjects.size() == 12000);
  CHECK(take.marker_names[11999] == "S11999:M");
  REQUIRE(take.warnings.size() == 1);
  CHECK(take.warnings[0] ==
        "built.c3d: several subjects (S0, S1, S2, S3, S4, S5, S6, S7, ... (12000 subjects)): labels "
        "keep their prefixes; --subject NAME keeps one subject's points with the prefix stripped");
  romface::tools::C3dReadOptions options;
  options.subject = "S11111";
  Take one;
  TakeError error;
  const std::vector<unsigned char> bytes = b.build();
  REQUIRE(romface::tools::parse_c3d(bytes.data(), bytes.size(), "built.c3d", one, error, options));
  CHECK(one.marker_names == std::vector<std::string>{"M"});
  options.subject = "Nobody";
  REQUIRE_FALSE(romface::tools::parse_c3d(bytes.data(), bytes.size(), "built.c3d", one, error, options));
  CHECK(error.message ==
        "subject \"Nobody\" is not in the file; its subjects are \"S0\", \"S1\", \"S2\", \"S3\", "
        "\"S4\", \"S5\", \"S6\", \"S7\", ... (12000 subjects)");
}

TEST_CASE("int16 coordinates times a huge POINT:SCALE beyond a float's range are missing") {
  C3dBuilder b;
  b.float_storage = false;
  b.scale = 1e35f;
  b.points = 2;
  b.frames = 1;
  b.sample = [](std::size_t, std::size_t, float out[4]) {
    out[0] = 1e38f;  // stored as 1000
    out[1] = out[2] = 1e36f;
    out[3] = 0.0f;
  };
  std::vector<unsigned char> bytes = b.build();
  // Point 2's X word becomes 32767: 3.3e39, beyond a float.
  const std::size_t data = (std::size_t(bytes[16]) + 256 * std::size_t(bytes[17]) - 1) * 512;
  bytes[data + 8] = 0xFF;
  bytes[data + 9] = 0x7F;
  const Take take = parse(bytes);
  CHECK(take.position(0, 0)[0] == Approx(1e38).epsilon(1e-6));
  CHECK(std::isnan(take.position(0, 1)[0]));
  CHECK(take.present(0, 0));
}

TEST_CASE("a rate that puts a frame's time beyond 2^32 s is refused") {
  C3dBuilder b;
  b.frames = 3;
  b.rate = 1.0f / 8589934592.0f;  // 2^-33 Hz: frame 3 at 2^34 s
  CHECK(parse_failure(b.build()).to_string() ==
        "built.c3d: the rate 1.164153218e-10 Hz puts frame 3 at 1.717986918e+10 s, beyond +-2^32 s (the "
        "take readers' limit for times)");
  b.rate = 1.0f / 1073741824.0f;  // 2^-30 Hz: frame 3 at 2^31 s
  CHECK(parse(b.build()).times[2] == 2147483648.0);
}

TEST_CASE("a rate above 1 MHz is refused, 1 MHz is read") {
  C3dBuilder b;
  b.frames = 3;
  b.rate = 2e6f;
  CHECK(parse_failure(b.build()).to_string() ==
        "built.c3d: the frame rate 2000000 Hz is above 1000000 Hz, the take readers' limit for a "
        "frame rate");
  b.rate = 1e6f;
  CHECK(parse(b.build()).data_rate_hz == 1e6);
}
