// The C3D writer's bytes, read without the project's reader (tests/support/c3d_bytes.h): the
// header words, the parameter section (processor byte, records found by walking the offsets,
// every parameter c3d.h promises), the float frame data with missing samples, labels past 255
// points (LABELS2), takes past 65,535 frames (TRIAL:ACTUAL_START_FIELD/END_FIELD), the errors,
// and save_c3d's atomic write.
#include <catch2/catch.hpp>

#include "no_temp_files.h"

#include <romface/romface.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "c3d.h"
#include "c3d_bytes.h"
#include "run_process.h"
#include "temp_dir.h"

using romface::tools::C3dWriteOptions;
using romface::tools::LengthUnit;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::C3dBytes;
using romface_test::parse_c3d_bytes;

namespace {

const romface_test::TempDir kTemp("c3d_write");
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// frames x markers, marker m at (m + f/8, 100 + m * 0.3 - f, -f * 0.1 - m) with odd decimals.
Take make_take(std::size_t frames, std::size_t markers, long first_frame = 1) {
  Take take;
  take.data_rate_hz = 120.0;
  take.camera_rate_hz = 120.0;
  take.resize(frames, markers);
  for (std::size_t m = 0; m < markers; ++m) take.marker_names[m] = "M" + std::to_string(m + 1);
  for (std::size_t f = 0; f < frames; ++f) {
    take.frame_numbers[f] = first_frame + static_cast<long>(f);
    take.times[f] = static_cast<double>(take.frame_numbers[f] - 1) / take.data_rate_hz;
    for (std::size_t m = 0; m < markers; ++m) {
      double* p = take.position(f, m);
      p[0] = static_cast<double>(m) + static_cast<double>(f) / 8.0 + 0.123456789;
      p[1] = 100.0 + static_cast<double>(m) * 0.3 - static_cast<double>(f);
      p[2] = -static_cast<double>(f) * 0.1 - static_cast<double>(m);
    }
  }
  return take;
}

C3dBytes written(const Take& take, const C3dWriteOptions& options = {}) {
  std::string bytes, error;
  const bool ok = romface::tools::format_c3d(take, bytes, error, options);
  INFO(error);
  REQUIRE(ok);
  REQUIRE(error.empty());
  return parse_c3d_bytes(bytes);
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
  return text;
}

std::string version_text() {
  const std::uint32_t v = romface_version();
  return std::to_string(v >> 16) + "." + std::to_string((v >> 8) & 0xff) + "." + std::to_string(v & 0xff);
}

}  // namespace

TEST_CASE("C3D header: Intel, float storage, points, frames, scale, data start, rate") {
  const Take take = make_take(10, 3, 5);
  const C3dBytes c3d = written(take);
  CHECK(static_cast<unsigned char>(c3d.bytes[0]) == 2);     // parameter block
  CHECK(static_cast<unsigned char>(c3d.bytes[1]) == 0x50);  // key
  CHECK(c3d.word(2) == 3);                                  // points
  CHECK(c3d.word(3) == 0);                                  // analog words per frame
  CHECK(c3d.word(4) == 5);                                  // first frame
  CHECK(c3d.word(5) == 14);                                 // last frame
  CHECK(c3d.word(6) == 0);                                  // max interpolation gap
  const float scale = c3d.header_float(7);
  CHECK(scale < 0.0f);  // float storage
  // The scale integer storage would need: the largest coordinate / 32000.
  double largest = 0.0;
  for (std::size_t i = 0; i < take.positions.size(); ++i)
    largest = std::max(largest, static_cast<double>(std::abs(static_cast<float>(take.positions[i]))));
  CHECK(largest == Approx(100.6));
  CHECK(scale == -static_cast<float>(largest / 32000.0));
  CHECK(c3d.word(10) == 0);  // analog samples per frame
  CHECK(c3d.header_float(11) == 120.0f);
  for (std::size_t w = 13; w <= 256; ++w) {
    INFO("word " << w);
    CHECK(c3d.word(w) == 0);  // no label/range section (148), no events (150, 151)
  }
  // The parameter section's header.
  CHECK(c3d.parameter_section_header[0] == 0x01);
  CHECK(c3d.parameter_section_header[1] == 0x50);
  CHECK(c3d.parameter_section_header[3] == 84);  // Intel
  const std::size_t blocks = c3d.parameter_section_header[2];
  CHECK(c3d.word(9) == 2 + blocks);  // the data starts in the block after the parameters
  CHECK(c3d.at("POINT", "DATA_START").int16() == static_cast<std::int16_t>(c3d.word(9)));
  CHECK(c3d.at("POINT", "SCALE").real() == scale);
  // 10 frames x 3 points x 16 bytes, padded to a whole block.
  CHECK(c3d.bytes.size() == std::size_t(c3d.word(9) - 1) * 512 + 512);
  for (std::size_t i = std::size_t(c3d.word(9) - 1) * 512 + 480; i < c3d.bytes.size(); ++i) CHECK(c3d.bytes[i] == '\0');
}

TEST_CASE("C3D parameters: every record reached by its offset, the groups and values c3d.h lists") {
  Take take = make_take(4, 2);
  take.units = LengthUnit::centimetres;
  take.marker_names = {"Chin", "LeftEar_Long_Name"};
  take.marker_descriptions = {"the chin", ""};
  const C3dBytes c3d = written(take);
  // The last record's offset is 0, no other is.
  REQUIRE(!c3d.offsets.empty());
  CHECK(c3d.offsets.back() == 0);
  for (std::size_t i = 0; i + 1 < c3d.offsets.size(); ++i) CHECK(c3d.offsets[i] > 0);
  std::vector<std::string> groups;
  for (const auto& g : c3d.groups) {
    groups.push_back(g.name);
    CHECK(g.id < 0);
  }
  CHECK(groups == std::vector<std::string>{"POINT", "ANALOG", "MANUFACTURER"});  // no TRIAL
  CHECK(c3d.at("POINT", "USED").type == 2);
  CHECK(c3d.at("POINT", "USED").dims.empty());
  CHECK(c3d.at("POINT", "USED").int16() == 2);
  CHECK(c3d.at("POINT", "FRAMES").int16() == 4);
  CHECK(c3d.at("POINT", "RATE").type == 4);
  CHECK(c3d.at("POINT", "RATE").real() == 120.0f);
  CHECK(c3d.at("POINT", "UNITS").type == -1);
  CHECK(c3d.at("POINT", "UNITS").text() == "cm");
  const auto& labels = c3d.at("POINT", "LABELS");
  CHECK(labels.type == -1);
  CHECK(labels.dims == std::vector<int>{17, 2});
  CHECK(labels.text(0) == "Chin             ");
  CHECK(labels.text(1) == "LeftEar_Long_Name");
  const auto& descriptions = c3d.at("POINT", "DESCRIPTIONS");
  CHECK(descriptions.dims == std::vector<int>{8, 2});
  CHECK(descriptions.text(0) == "the chin");
  CHECK(trimmed(descriptions.text(1)).empty());
  CHECK(c3d.find("POINT", "LABELS2") == nullptr);
  CHECK(c3d.at("ANALOG", "USED").int16() == 0);
  CHECK(c3d.at("ANALOG", "RATE").real() == 120.0f);
  CHECK(c3d.at("MANUFACTURER", "COMPANY").text() == "romface");
  CHECK(c3d.at("MANUFACTURER", "SOFTWARE").text() == "romface");
  CHECK(c3d.at("MANUFACTURER", "VERSION").text() == version_text());
  CHECK(c3d.find("TRIAL", "ACTUAL_START_FIELD") == nullptr);

  // No descriptions in the take: an empty one per point.
  take.marker_descriptions.clear();
  take.units = LengthUnit::metres;
  const C3dBytes plain = written(take);
  CHECK(plain.at("POINT", "UNITS").text() == "m");
  CHECK(plain.at("POINT", "DESCRIPTIONS").dims == std::vector<int>{1, 2});
  CHECK(plain.at("POINT", "DESCRIPTIONS").data == "  ");
}

TEST_CASE("C3D frames: X Y Z residual floats per point, missing samples 0 0 0 -1") {
  Take take = make_take(6, 3);
  take.position(2, 1)[1] = kNaN;  // one coordinate missing: the sample is missing
  take.position(4, 0)[0] = take.position(4, 0)[1] = take.position(4, 0)[2] = kNaN;
  const C3dBytes c3d = written(take);
  const std::size_t data = c3d.word(9);
  for (std::size_t f = 0; f < 6; ++f)
    for (std::size_t m = 0; m < 3; ++m) {
      INFO("frame " << f << " marker " << m);
      const bool missing = (f == 2 && m == 1) || (f == 4 && m == 0);
      for (std::size_t c = 0; c < 3; ++c) {
        const float value = c3d.data(data, 3, f, m * 4 + c);
        if (missing) {
          CHECK(value == 0.0f);
        } else {
          CHECK(value == static_cast<float>(take.position(f, m)[c]));
          // double -> float -> double -> float is stable: a reader gets these floats back.
          CHECK(static_cast<float>(static_cast<double>(value)) == value);
        }
      }
      CHECK(c3d.data(data, 3, f, m * 4 + 3) == (missing ? -1.0f : 0.0f));
    }
}

TEST_CASE("C3D labels past 255 points: LABELS holds 255, LABELS2 the rest, DESCRIPTIONS2 alike") {
  const Take take = make_take(2, 300);
  const C3dBytes c3d = written(take);
  CHECK(c3d.word(2) == 300);
  CHECK(c3d.at("POINT", "USED").int16() == 300);
  const auto& labels = c3d.at("POINT", "LABELS");
  const auto& labels2 = c3d.at("POINT", "LABELS2");
  CHECK(labels.dims == std::vector<int>{4, 255});
  CHECK(labels2.dims == std::vector<int>{4, 45});
  CHECK(labels.text(0) == "M1  ");
  CHECK(labels.text(254) == "M255");
  CHECK(labels2.text(0) == "M256");
  CHECK(labels2.text(44) == "M300");
  CHECK(c3d.find("POINT", "LABELS3") == nullptr);
  CHECK(c3d.at("POINT", "DESCRIPTIONS").dims == std::vector<int>{1, 255});
  CHECK(c3d.at("POINT", "DESCRIPTIONS2").dims == std::vector<int>{1, 45});
  // The data: 300 points per frame, the last point of the last frame.
  CHECK(c3d.data(c3d.word(9), 300, 1, 299 * 4 + 2) == static_cast<float>(take.position(1, 299)[2]));

  // Long labels: a parameter record is at most 32767 bytes, so fewer than 255 fit one.
  Take wide = make_take(1, 400);
  for (std::size_t m = 0; m < 400; ++m) wide.marker_names[m] = std::string(200, 'A') + std::to_string(m);
  const C3dBytes w = written(wide);
  std::size_t total = 0;
  for (const auto& p : w.parameters) {
    if (p.group != "POINT" || p.name.rfind("LABELS", 0) != 0) continue;
    CHECK(p.dims[0] == 203);
    CHECK(p.data.size() + 64 < 32767);
    total += static_cast<std::size_t>(p.dims[1]);
  }
  CHECK(total == 400);
  CHECK(w.at("POINT", "LABELS").dims[1] == 161);
  CHECK(trimmed(w.at("POINT", "LABELS3").text(77)) == std::string(200, 'A') + "399");
}

TEST_CASE("C3D past 65,535 frames: POINT:FRAMES 65535, TRIAL:ACTUAL_START/END_FIELD low and high words") {
  const Take take = make_take(70000, 1);
  const C3dBytes c3d = written(take);
  CHECK(c3d.word(4) == 1);
  CHECK(c3d.word(5) == 65535);  // min(65535, last frame)
  CHECK(c3d.at("POINT", "FRAMES").uint16() == 65535);
  const auto& start = c3d.at("TRIAL", "ACTUAL_START_FIELD");
  const auto& end = c3d.at("TRIAL", "ACTUAL_END_FIELD");
  CHECK(start.type == 2);
  CHECK(start.dims == std::vector<int>{2});
  CHECK(start.uint16(0) == 1);
  CHECK(start.uint16(1) == 0);
  CHECK(end.uint16(0) == (70000 & 0xffff));
  CHECK(end.uint16(1) == 1);
  CHECK(c3d.bytes.size() == std::size_t(c3d.word(9) - 1) * 512 + (70000 * 16 + 511) / 512 * 512);
  CHECK(c3d.data(c3d.word(9), 1, 69999, 0) == static_cast<float>(take.position(69999, 0)[0]));

  // Fewer frames that end past 65,535: the count fits POINT:FRAMES, the numbers need TRIAL.
  C3dWriteOptions options;
  options.first_frame = 65000;
  const C3dBytes late = written(make_take(1000, 1), options);
  CHECK(late.word(4) == 65000);
  CHECK(late.word(5) == 65535);
  CHECK(late.at("POINT", "FRAMES").int16() == 1000);
  CHECK(late.at("TRIAL", "ACTUAL_START_FIELD").uint16(0) == 65000);
  CHECK(late.at("TRIAL", "ACTUAL_END_FIELD").uint16(0) == ((65000 + 999) & 0xffff));
  CHECK(late.at("TRIAL", "ACTUAL_END_FIELD").uint16(1) == 1);
}

TEST_CASE("C3D first frame: the option, else the take's first frame number (>= 1), else 1") {
  CHECK(written(make_take(3, 1, 101)).word(4) == 101);
  CHECK(written(make_take(3, 1, 101)).word(5) == 103);
  CHECK(written(make_take(3, 1, 0)).word(4) == 1);  // a TRC counting from 0
  CHECK(written(make_take(3, 1, 0)).word(5) == 3);
  C3dWriteOptions options;
  options.first_frame = 7;
  CHECK(written(make_take(3, 1, 101), options).word(4) == 7);
  Take none = make_take(3, 1);
  CHECK(written(none).word(4) == 1);
}

TEST_CASE("C3D writer errors: what cannot be written, and the message naming the culprit") {
  std::string bytes = "old", error;
  struct Case {
    Take take;
    std::string message;
  };
  std::vector<Case> cases;
  cases.push_back({make_take(3, 0), "the take has no markers: a C3D needs at least one 3D point"});
  cases.push_back({make_take(0, 2), "the take has no frames: a C3D needs at least one"});
  Take slow = make_take(3, 2);
  slow.data_rate_hz = 0.0;
  cases.push_back({slow, "frame rate 0 Hz is not a positive rate a C3D can store (32-bit float)"});
  Take nan_rate = make_take(3, 2);
  nan_rate.data_rate_hz = kNaN;
  cases.push_back({nan_rate, "frame rate nan Hz is not a positive rate a C3D can store (32-bit float)"});
  Take huge = make_take(3, 2);
  huge.position(1, 1)[2] = 1e300;
  cases.push_back({huge, "marker \"M2\", frame 2 (row 2): Z = 1e+300 does not fit a 32-bit float"});
  Take long_name = make_take(3, 2);
  long_name.marker_names[1] = std::string(256, 'N');
  cases.push_back({long_name, "marker 2 \"" + std::string(40, 'N') +
                                  "...\": its name is 256 bytes; a C3D string holds at most 255"});
  Take long_description = make_take(3, 2);
  long_description.marker_descriptions = {"", std::string(300, 'd')};
  cases.push_back({long_description, "marker 2 \"M2\": its description is 300 bytes; a C3D string holds at most 255"});
  Take crowded = make_take(1, 65536);
  cases.push_back({crowded, "65536 markers: a C3D holds at most 65535 3D points"});
  Take wordy = make_take(1, 3000);
  for (std::size_t m = 0; m < 3000; ++m) wordy.marker_names[m] = std::string(60, 'W') + std::to_string(m);
  cases.push_back({wordy, "the parameters (labels and descriptions included) need 384 blocks of 512 bytes; a "
                          "C3D parameter section holds at most 255"});
  C3dWriteOptions far;
  far.first_frame = 2147483647;
  for (const Case& c : cases) {
    INFO(c.message);
    CHECK_FALSE(romface::tools::format_c3d(c.take, bytes, error));
    CHECK(error == c.message);
    CHECK(bytes.empty());
  }
  CHECK_FALSE(romface::tools::format_c3d(make_take(2, 1), bytes, error, far));
  CHECK(error == "the last frame number 2147483648 is past 2147483647 (TRIAL:ACTUAL_END_FIELD)");

  // A sink that fails stops the write.
  std::size_t calls = 0;
  CHECK_FALSE(romface::tools::write_c3d(make_take(50000, 2), [&](const void*, std::size_t) { return ++calls < 3; },
                                        error));
  CHECK(error == "write failed");
  CHECK(calls == 3);
}

TEST_CASE("C3D write_c3d streams: the frames come in pieces, the same bytes as format_c3d") {
  const Take take = make_take(20000, 41);
  std::string whole, error;
  REQUIRE(romface::tools::format_c3d(take, whole, error));
  std::string pieces;
  std::size_t calls = 0, largest = 0;
  REQUIRE(romface::tools::write_c3d(take, [&](const void* bytes, std::size_t size) {
    ++calls;
    largest = std::max(largest, size);
    pieces.append(static_cast<const char*>(bytes), size);
    return true;
  }, error));
  CHECK(pieces == whole);
  CHECK(calls > 10);
  CHECK(largest <= 256 * 1024);  // never the whole take (13 MB) at once
}

TEST_CASE("save_c3d: atomic (the bytes of format_c3d, no temp file left), errors name the file") {
  const Take take = make_take(5, 2);
  const std::string path = kTemp.file("saved.c3d");
  TakeError error;
  REQUIRE(romface::tools::save_c3d(path, take, error));
  std::string bytes, why;
  REQUIRE(romface::tools::format_c3d(take, bytes, why));
  CHECK(romface_test::read_text_file(path) == bytes);
  CHECK(romface_test::no_temp_files_of(path));

  const std::string missing = kTemp.path() + "/no/such/folder/x.c3d";
  CHECK_FALSE(romface::tools::save_c3d(missing, take, error));
  CHECK_THAT(error.to_string(), Catch::StartsWith(missing + ": cannot create " + missing + ".tmp."));
  CHECK_THAT(error.to_string(), Catch::EndsWith(": No such file or directory"));
  CHECK_FALSE(romface::tools::save_c3d(path, make_take(0, 2), error));
  CHECK(error.to_string() == path + ": the take has no frames: a C3D needs at least one");
  CHECK(romface_test::read_text_file(path) == bytes);  // the old file stays
  CHECK(romface_test::no_temp_files_of(path));
}
