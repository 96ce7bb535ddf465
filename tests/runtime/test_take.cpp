// Baked takes: the .take format (docs/take-format.md) byte for byte, its validation (every
// failure with its exact code and culprit), atomic saving, sampling, one allocation per take.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "romface/romface.h"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---- an independent writer of the documented format (not the library's code) ---------------

// Bitwise CRC-32 (IEEE, reflected 0xEDB88320, init/xorout 0xFFFFFFFF), as a reader in another
// language would write it from the doc.
uint32_t crc32_bitwise(const uint8_t* p, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return ~crc;
}

void put_u32(Bytes& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(Bytes& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_f32(Bytes& b, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  put_u32(b, bits);
}
void put_f64(Bytes& b, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  put_u64(b, bits);
}
void put_tag(Bytes& b, const char* tag) { b.insert(b.end(), tag, tag + 4); }
uint32_t get_u32(const Bytes& b, size_t at) {
  return static_cast<uint32_t>(b[at]) | static_cast<uint32_t>(b[at + 1]) << 8 |
         static_cast<uint32_t>(b[at + 2]) << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
}

// Builds .take files piece by piece, so tests can break exactly one thing.
struct FileBuilder {
  uint32_t version = 1;
  uint32_t header_size = 24;
  uint32_t header_flags = 0;
  Bytes extra_header;  // bytes after the 24 known ones (header_size must account for them)
  struct Chunk {
    std::string tag;
    Bytes payload;
  };
  std::vector<Chunk> chunks;

  static Bytes info(double rate, uint64_t frames, uint32_t markers, uint32_t flags = 0,
                    const char* units = "mm") {
    Bytes p;
    put_f64(p, rate);
    put_u64(p, frames);
    put_u32(p, markers);
    put_u32(p, flags);
    char field[8] = {};
    std::memcpy(field, units, std::strlen(units));
    p.insert(p.end(), field, field + 8);
    return p;
  }
  static Bytes names(const std::vector<std::string>& list) {
    Bytes p;
    for (const std::string& n : list) {
      p.insert(p.end(), n.begin(), n.end());
      p.push_back(0);
    }
    return p;
  }
  static Bytes times(const std::vector<double>& list) {
    Bytes p;
    for (double t : list) put_f64(p, t);
    return p;
  }
  static Bytes data(const std::vector<float>& list) {
    Bytes p;
    for (float v : list) put_f32(p, v);
    return p;
  }

  // The small standard take: 3 markers, 4 frames at 100 Hz, one missing marker.
  static FileBuilder standard() {
    FileBuilder f;
    f.chunks.push_back({"INFO", info(100.0, 4, 3, ROMFACE_TAKE_CLEANED, "mm")});
    f.chunks.push_back({"NAME", names({"jaw", "lip_upper", "brow_l"})});
    f.chunks.push_back({"TIME", times({0.0, 0.01, 0.02, 0.05})});
    std::vector<float> values;
    for (int i = 0; i < 4 * 3 * 3; ++i) values.push_back(static_cast<float>(i) * 0.5f - 3.0f);
    values[1 * 9 + 3 + 0] = kNaN;  // frame 1, marker 1, x missing
    f.chunks.push_back({"DATA", data(values)});
    return f;
  }

  Chunk* find(const std::string& tag) {
    for (Chunk& c : chunks)
      if (c.tag == tag) return &c;
    return nullptr;
  }

  // The file, END and its CRC included (`crc_xor` != 0 breaks the checksum on purpose).
  Bytes build(uint32_t crc_xor = 0) const {
    Bytes b = {'R', 'F', 'T', 'A', 'K', 'E', 0, 0};
    put_u32(b, version);
    put_u32(b, header_size);
    put_u32(b, header_flags);
    put_u32(b, 0);
    b.insert(b.end(), extra_header.begin(), extra_header.end());
    for (const Chunk& c : chunks) {
      put_tag(b, c.tag.c_str());
      put_u32(b, static_cast<uint32_t>(c.payload.size()));
      b.insert(b.end(), c.payload.begin(), c.payload.end());
      while (b.size() % 8 != 0) b.push_back(0);
    }
    put_tag(b, "END ");
    put_u32(b, 4);
    put_u32(b, crc32_bitwise(b.data(), b.size()) ^ crc_xor);
    put_u32(b, 0);
    return b;
  }
};

// ---- helpers over the library -----------------------------------------------------------------

struct TakeHandle {
  romface_take* take = nullptr;
  ~TakeHandle() { romface_take_destroy(take); }
};

romface_result load(const Bytes& bytes, romface_error* error, romface_take** out = nullptr,
                    const char* name = "jaw.take") {
  romface_load_desc desc{};
  desc.source_name = name;
  romface_take* take = nullptr;
  const romface_result r = romface_take_load_memory(bytes.data(), bytes.size(), &desc, &take, error);
  if (r != ROMFACE_OK) REQUIRE(take == nullptr);
  if (out)
    *out = take;
  else
    romface_take_destroy(take);
  return r;
}

Bytes save(const romface_take* take) {
  size_t size = 0;
  REQUIRE(romface_take_save_memory(take, nullptr, 0, &size) == ROMFACE_OK);
  Bytes bytes(size);
  size_t written = 0;
  REQUIRE(romface_take_save_memory(take, bytes.data(), bytes.size(), &written) == ROMFACE_OK);
  REQUIRE(written == size);
  return bytes;
}

Bytes read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A clean scratch folder per test under ROMFACE_TEST_TMP_DIR.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(ROMFACE_TEST_TMP_DIR) / ("take_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A desc over owned arrays.
struct DescData {
  std::vector<std::string> names;
  std::vector<const char*> name_ptrs;
  std::vector<double> times;
  std::vector<float> markers;
  romface_take_desc desc{};

  DescData(size_t marker_count, size_t frame_count, double rate = 120.0) {
    for (size_t m = 0; m < marker_count; ++m) names.push_back("marker_" + std::to_string(m));
    for (size_t f = 0; f < frame_count; ++f) times.push_back(0.25 + static_cast<double>(f) / rate);
    for (size_t i = 0; i < marker_count * frame_count * 3; ++i)
      markers.push_back(static_cast<float>(i % 97) * 1.25f - 40.0f);
    desc.rate_hz = rate;
    desc.units = "mm";
    refresh();
  }
  romface_take_desc& refresh() {
    name_ptrs.clear();
    for (const std::string& n : names) name_ptrs.push_back(n.c_str());
    desc.marker_count = names.size();
    desc.marker_names = name_ptrs.data();
    desc.frame_count = times.size();
    desc.times = times.data();
    desc.markers = markers.data();
    return desc;
  }
  float& at(size_t frame, size_t marker, size_t axis) {
    return markers[(frame * names.size() + marker) * 3 + axis];
  }
};

romface_take* create(const romface_take_desc& desc) {
  romface_take* take = nullptr;
  romface_error error{};
  INFO(error.message);
  REQUIRE(romface_take_create(&desc, &take, &error) == ROMFACE_OK);
  REQUIRE(take != nullptr);
  return take;
}

void require_same_take(const romface_take* a, const romface_take* b) {
  REQUIRE(romface_take_marker_count(a) == romface_take_marker_count(b));
  REQUIRE(romface_take_frame_count(a) == romface_take_frame_count(b));
  CHECK(same_bits(romface_take_rate_hz(a), romface_take_rate_hz(b)));
  CHECK(std::string(romface_take_units(a)) == romface_take_units(b));
  CHECK(romface_take_flags(a) == romface_take_flags(b));
  const size_t markers = romface_take_marker_count(a);
  for (size_t m = 0; m < markers; ++m)
    CHECK(std::string(romface_take_marker_name(a, m)) == romface_take_marker_name(b, m));
  for (size_t f = 0; f < romface_take_frame_count(a); ++f) {
    REQUIRE(same_bits(romface_take_frame_time(a, f), romface_take_frame_time(b, f)));
    const float* fa = romface_take_frame_markers(a, f);
    const float* fb = romface_take_frame_markers(b, f);
    for (size_t i = 0; i < markers * 3; ++i) REQUIRE(same_bits(fa[i], fb[i]));
  }
}

bool contains(const char* haystack, const std::string& needle) {
  return std::string(haystack).find(needle) != std::string::npos;
}

}  // namespace

// =================================================================================================
// Round trips and the byte-exact format
// =================================================================================================

TEST_CASE("take: create -> save_memory -> load_memory keeps names, times and data bitwise",
          "[take]") {
  DescData d(5, 37, 119.88);
  d.names[3] = "FaceRobot_LEyebrowMid";
  d.times[10] += 0.0004;  // irregular times survive
  d.times[11] = d.times[10];  // equal neighbours are allowed
  d.at(4, 2, 1) = kNaN;
  uint32_t payload_bits = 0x7FC12345u;  // a NaN with a payload must survive bit for bit
  std::memcpy(&d.at(6, 0, 0), &payload_bits, 4);
  d.at(7, 1, 2) = -0.0f;
  d.desc.units = "cm";
  d.desc.flags = ROMFACE_TAKE_CLEANED;
  d.refresh();
  TakeHandle original{create(d.desc)};

  const Bytes bytes = save(original.take);
  CHECK(bytes.size() % 8 == 0);
  TakeHandle loaded;
  romface_error error{};
  INFO(error.message);
  REQUIRE(load(bytes, &error, &loaded.take) == ROMFACE_OK);
  CHECK(error.code == ROMFACE_OK);
  CHECK(error.message[0] == '\0');
  require_same_take(original.take, loaded.take);
  CHECK(std::string(romface_take_units(loaded.take)) == "cm");
  CHECK(romface_take_flags(loaded.take) == ROMFACE_TAKE_CLEANED);
  CHECK(romface_take_rate_hz(loaded.take) == 119.88);
  CHECK(romface_take_marker_index(loaded.take, "FaceRobot_LEyebrowMid") == 3);
  CHECK(romface_take_marker_index(loaded.take, "nope") == -1);
  uint32_t loaded_bits;
  std::memcpy(&loaded_bits, romface_take_frame_markers(loaded.take, 6), 4);
  CHECK(loaded_bits == payload_bits);
  // Saving what was loaded gives the same bytes.
  CHECK(save(loaded.take) == bytes);
}

TEST_CASE("take: save_memory reports its size and refuses a small buffer", "[take]") {
  DescData d(2, 3);
  TakeHandle take{create(d.desc)};
  size_t size = 0;
  REQUIRE(romface_take_save_memory(take.take, nullptr, 0, &size) == ROMFACE_OK);
  // header 24 + INFO 8+32 + NAME 8+(9+9 -> 24) + TIME 8+24 + DATA 8+72 + END 8+8
  CHECK(size == 24 + 40 + 32 + 32 + 80 + 16);
  Bytes buffer(size, 0xAB);
  size_t reported = 0;
  CHECK(romface_take_save_memory(take.take, buffer.data(), size - 1, &reported) ==
        ROMFACE_ERROR_BUFFER_TOO_SMALL);
  CHECK(reported == size);
  CHECK(buffer[0] == 0xAB);  // nothing written
  CHECK(romface_take_save_memory(take.take, buffer.data(), size, nullptr) == ROMFACE_OK);
  CHECK(romface_take_save_memory(nullptr, buffer.data(), size, &reported) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_take_save_memory(take.take, nullptr, 0, nullptr) == ROMFACE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("take: the writer produces exactly the documented bytes", "[take][format]") {
  // A file built from docs/take-format.md by the independent builder above...
  const FileBuilder f = FileBuilder::standard();
  const Bytes expected = f.build();
  // ...loads, and the library writes the same take back byte for byte.
  TakeHandle take;
  romface_error error{};
  INFO(error.message);
  REQUIRE(load(expected, &error, &take.take) == ROMFACE_OK);
  CHECK(save(take.take) == expected);
  CHECK(romface_take_marker_count(take.take) == 3);
  CHECK(romface_take_frame_count(take.take) == 4);
  CHECK(std::string(romface_take_marker_name(take.take, 1)) == "lip_upper");
  CHECK(romface_take_frame_time(take.take, 3) == 0.05);
  CHECK(romface_take_duration(take.take) == 0.05);
  CHECK(std::isnan(romface_take_frame_markers(take.take, 1)[3]));
  CHECK(romface_take_frame_markers(take.take, 3)[8] == 35.0f * 0.5f - 3.0f);
  // The CRC used is the standard one (check value of "123456789").
  const char* check = "123456789";
  CHECK(crc32_bitwise(reinterpret_cast<const uint8_t*>(check), 9) == 0xCBF43926u);
  // And the exact prefix: magic, version 1, header size 24, flags 0, reserved 0, "INFO", 32.
  const Bytes prefix = {'R', 'F', 'T', 'A', 'K', 'E', 0, 0, 1, 0, 0, 0, 24, 0, 0, 0,
                        0,   0,   0,   0,   0,   0,   0, 0, 'I', 'N', 'F', 'O', 32, 0, 0, 0};
  CHECK(Bytes(expected.begin(), expected.begin() + 32) == prefix);
}

TEST_CASE("take: save_file -> load_file round trip", "[take][file]") {
  const fs::path dir = scratch("roundtrip");
  DescData d(4, 20);
  d.at(3, 1, 0) = kNaN;
  d.refresh();
  TakeHandle original{create(d.desc)};
  const std::string path = (dir / "jaw.take").string();
  romface_error error{};
  INFO(error.message);
  REQUIRE(romface_take_save_file(original.take, path.c_str(), &error) == ROMFACE_OK);
  CHECK(read_bytes(path) == save(original.take));
  TakeHandle loaded;
  REQUIRE(romface_take_load_file(path.c_str(), nullptr, &loaded.take, &error) == ROMFACE_OK);
  require_same_take(original.take, loaded.take);
  // Nothing but the target is left in the folder.
  size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    (void)entry;
    ++entries;
  }
  CHECK(entries == 1);

  // Errors from load_file name the file.
  Bytes broken = read_bytes(path);
  broken[40] ^= 0x10;
  write_bytes(dir / "broken.take", broken);
  romface_take* none = nullptr;
  CHECK(romface_take_load_file((dir / "broken.take").string().c_str(), nullptr, &none, &error) ==
        ROMFACE_ERROR_CORRUPT_DATA);
  CHECK(none == nullptr);
  CHECK(contains(error.message, "broken.take: offset "));
}

TEST_CASE("take: load_file of a missing file is an IO error naming it", "[take][file]") {
  const fs::path dir = scratch("missing");
  static char not_a_take;
  romface_take* take = reinterpret_cast<romface_take*>(&not_a_take);  // must be reset to NULL
  romface_error error{};
  const std::string path = (dir / "nothere.take").string();
  CHECK(romface_take_load_file(path.c_str(), nullptr, &take, &error) == ROMFACE_ERROR_IO);
  CHECK(take == nullptr);
  CHECK(error.code == ROMFACE_ERROR_IO);
  CHECK(contains(error.message, "nothere.take"));
  CHECK(contains(error.message, "No such file"));
}

// =================================================================================================
// Damage: truncation, corruption, wrong files, versions
// =================================================================================================

TEST_CASE("take: truncation at every byte offset is reported as TRUNCATED", "[take][robust]") {
  const Bytes bytes = FileBuilder::standard().build();
  for (size_t n = 0; n < bytes.size(); ++n) {
    const Bytes cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    romface_error error{};
    INFO("kept " << n << " of " << bytes.size() << " bytes: " << error.message);
    REQUIRE(load(cut, &error) == ROMFACE_ERROR_TRUNCATED);
    REQUIRE(error.code == ROMFACE_ERROR_TRUNCATED);
    REQUIRE(contains(error.message, "jaw.take: offset "));
  }
  romface_error error{};
  CHECK(load(bytes, &error) == ROMFACE_OK);
}

TEST_CASE("take: every single-byte corruption of a payload fails the checksum", "[take][robust]") {
  const Bytes bytes = FileBuilder::standard().build();
  // Payload (and padding) bytes: everything after the header except chunk headers.
  std::vector<bool> is_payload(bytes.size(), false);
  size_t at = 24;
  while (at < bytes.size()) {
    const size_t size = get_u32(bytes, at + 4);
    const size_t end = at + 8 + ((size + 7) & ~size_t{7});
    for (size_t i = at + 8; i < end; ++i) is_payload[i] = true;
    at = end;
  }
  size_t checked = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (const uint8_t flip : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xFF}}) {
      Bytes damaged = bytes;
      damaged[i] ^= flip;
      romface_error error{};
      const romface_result r = load(damaged, &error);
      INFO("byte " << i << " ^ " << int{flip} << ": " << error.message);
      REQUIRE(r != ROMFACE_OK);  // anywhere: never accepted
      if (is_payload[i]) {
        REQUIRE(r == ROMFACE_ERROR_CORRUPT_DATA);
        ++checked;
      }
    }
  }
  CHECK(checked > 3 * 150);
}

TEST_CASE("take: a wrong checksum is CORRUPT_DATA naming both values", "[take][robust]") {
  romface_error error{};
  CHECK(load(FileBuilder::standard().build(0x1), &error) == ROMFACE_ERROR_CORRUPT_DATA);
  CHECK(contains(error.message, "checksum mismatch"));
  CHECK(contains(error.message, "CRC-32 0x"));
}

TEST_CASE("take: other files are WRONG_FORMAT", "[take][robust]") {
  romface_error error{};
  Bytes bytes = FileBuilder::standard().build();
  bytes[0] = 'X';
  CHECK(load(bytes, &error) == ROMFACE_ERROR_WRONG_FORMAT);
  CHECK(contains(error.message, "jaw.take: offset 0: not a romface take"));
  const std::string json = "{\"format\": \"romface.profile\", \"version\": 1}";
  CHECK(load(Bytes(json.begin(), json.end()), &error) == ROMFACE_ERROR_WRONG_FORMAT);
  const Bytes png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 0};
  CHECK(load(png, &error) == ROMFACE_ERROR_WRONG_FORMAT);
  CHECK(contains(error.message, "89 50 4E 47"));
  // A short prefix of something else is still the wrong format, not a truncation.
  CHECK(load(Bytes{'R', 'F', 'X'}, &error) == ROMFACE_ERROR_WRONG_FORMAT);
}

TEST_CASE("take: version 2 and unknown header flags are UNSUPPORTED_VERSION", "[take][robust]") {
  romface_error error{};
  FileBuilder f = FileBuilder::standard();
  f.version = 2;
  CHECK(load(f.build(), &error) == ROMFACE_ERROR_UNSUPPORTED_VERSION);
  CHECK(contains(error.message, "jaw.take: offset 8: take format version 2 is not supported"));
  f.version = 0;
  CHECK(load(f.build(), &error) == ROMFACE_ERROR_UNSUPPORTED_VERSION);
  f.version = 1;
  f.header_flags = 0x4;
  CHECK(load(f.build(), &error) == ROMFACE_ERROR_UNSUPPORTED_VERSION);
  CHECK(contains(error.message, "offset 16: header flags 0x00000004"));
}

TEST_CASE("take: unknown chunks and a longer header are skipped", "[take][compat]") {
  const FileBuilder standard = FileBuilder::standard();
  TakeHandle reference;
  romface_error error{};
  REQUIRE(load(standard.build(), &error, &reference.take) == ROMFACE_OK);

  FileBuilder f = standard;
  f.chunks.insert(f.chunks.begin(), {"XTRA", Bytes{1, 2, 3}});         // odd size: padded
  f.chunks.insert(f.chunks.begin() + 3, {"note", Bytes(100, 0x55)});   // between known ones
  f.chunks.push_back({"ZERO", Bytes{}});                               // empty, last before END
  f.header_size = 40;
  f.extra_header = Bytes(16, 0xEE);
  const Bytes bytes = f.build();
  TakeHandle loaded;
  INFO(error.message);
  REQUIRE(load(bytes, &error, &loaded.take) == ROMFACE_OK);
  require_same_take(reference.take, loaded.take);

  // Known chunks may come in any order before END.
  FileBuilder reordered = standard;
  std::swap(reordered.chunks[0], reordered.chunks[3]);
  std::swap(reordered.chunks[1], reordered.chunks[2]);
  TakeHandle again;
  REQUIRE(load(reordered.build(), &error, &again.take) == ROMFACE_OK);
  require_same_take(reference.take, again.take);

  // A longer INFO (future fields) is read as far as version 1 knows it.
  FileBuilder longer = standard;
  longer.find("INFO")->payload.resize(44, 0x77);
  TakeHandle longer_take;
  REQUIRE(load(longer.build(), &error, &longer_take.take) == ROMFACE_OK);
  require_same_take(reference.take, longer_take.take);
}

TEST_CASE("take: structural damage with a valid checksum names the chunk", "[take][robust]") {
  romface_error error{};
  auto expect = [&](FileBuilder f, romface_result code, const std::string& text) {
    const romface_result r = load(f.build(), &error);
    INFO(error.message);
    CHECK(r == code);
    CHECK(error.code == code);
    CHECK(contains(error.message, text));
  };

  SECTION("DATA too short for the counts") {
    FileBuilder f = FileBuilder::standard();
    f.find("DATA")->payload.resize(100);
    // header 24, INFO 40, NAME 8+24 -> 32, TIME 8+32 -> 40: DATA at 136
    expect(f, ROMFACE_ERROR_CORRUPT_DATA,
           "jaw.take: offset 136: chunk DATA holds 100 bytes, 4 frames x 3 markers need 144");
  }
  SECTION("DATA too long") {
    FileBuilder f = FileBuilder::standard();
    f.find("DATA")->payload.resize(148);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "chunk DATA holds 148 bytes");
  }
  SECTION("TIME does not match the frame count") {
    FileBuilder f = FileBuilder::standard();
    f.find("TIME")->payload = FileBuilder::times({0.0, 0.01, 0.02});
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "offset 96: chunk TIME holds 24 bytes, 4 frames need 32");
  }
  SECTION("NAME holds fewer names than INFO says") {
    FileBuilder f = FileBuilder::standard();
    f.find("NAME")->payload = FileBuilder::names({"jaw", "lip_upper_and_more"});
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "chunk NAME ends inside name 2");
  }
  SECTION("NAME holds more names than INFO says") {
    FileBuilder f = FileBuilder::standard();
    f.find("NAME")->payload = FileBuilder::names({"jaw", "lip", "brow", "x"});
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "chunk NAME holds 2 bytes after its 3 names");
  }
  SECTION("INFO too short") {
    FileBuilder f = FileBuilder::standard();
    f.find("INFO")->payload.resize(24);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "offset 24: chunk INFO holds 24 bytes, needs at least 32");
  }
  SECTION("a known chunk twice") {
    FileBuilder f = FileBuilder::standard();
    f.chunks.push_back(f.chunks[2]);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "second chunk TIME (the first is at offset 96)");
  }
  SECTION("each required chunk missing") {
    for (const char* tag : {"INFO", "NAME", "TIME", "DATA"}) {
      FileBuilder f = FileBuilder::standard();
      for (size_t i = 0; i < f.chunks.size(); ++i)
        if (f.chunks[i].tag == tag) f.chunks.erase(f.chunks.begin() + static_cast<long>(i));
      expect(f, ROMFACE_ERROR_MISSING_FIELD, std::string("required chunk ") + tag + " is missing");
    }
  }
  SECTION("a header size that is not a multiple of 8") {
    FileBuilder f = FileBuilder::standard();
    f.header_size = 28;
    f.extra_header = Bytes(4, 0);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "offset 12: header size 28 is invalid");
  }
  SECTION("counts whose data size overflows") {
    FileBuilder f = FileBuilder::standard();
    f.find("INFO")->payload = FileBuilder::info(100.0, 4, 0xFFFFFFFFu);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA,
           "chunk DATA holds 144 bytes, 4 frames x 4294967295 markers need more than a chunk");
    f.find("INFO")->payload = FileBuilder::info(100.0, 0x2000000000000001ull, 3);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "chunk TIME holds 32 bytes, 2305843009213693953 frames");
    f.find("INFO")->payload = FileBuilder::info(100.0, 0xFFFFFFFFFFFFFFFFull, 0xFFFFFFFFu);
    expect(f, ROMFACE_ERROR_CORRUPT_DATA, "chunk TIME holds 32 bytes");
  }
}

TEST_CASE("take: bytes around END are checked", "[take][robust]") {
  romface_error error{};
  Bytes bytes = FileBuilder::standard().build();
  Bytes longer = bytes;
  longer.insert(longer.end(), 8, 0);
  CHECK(load(longer, &error) == ROMFACE_ERROR_CORRUPT_DATA);
  CHECK(contains(error.message, "8 bytes follow the END chunk"));
  // END with the wrong size.
  Bytes wrong = bytes;
  wrong[wrong.size() - 12] = 8;
  CHECK(load(wrong, &error) == ROMFACE_ERROR_CORRUPT_DATA);
  CHECK(contains(error.message, "chunk END holds 8 bytes, expected 4"));
  wrong[wrong.size() - 12] = 9;  // 16 bytes with padding: more than the file holds
  CHECK(load(wrong, &error) == ROMFACE_ERROR_TRUNCATED);
  wrong[wrong.size() - 12] = 0;
  CHECK(load(wrong, &error) == ROMFACE_ERROR_CORRUPT_DATA);
  CHECK(contains(error.message, "chunk END holds 0 bytes, expected 4"));
  // A chunk claiming 4 GiB.
  Bytes huge = bytes;
  huge[28] = huge[29] = huge[30] = huge[31] = 0xFF;
  CHECK(load(huge, &error) == ROMFACE_ERROR_TRUNCATED);
  CHECK(contains(error.message, "offset 24: chunk INFO declares 4294967295 payload bytes"));
}

TEST_CASE("take: bad values in a well-formed file are named", "[take][values]") {
  romface_error error{};
  auto expect = [&](FileBuilder f, romface_result code, const std::string& text) {
    const romface_result r = load(f.build(), &error);
    INFO(error.message);
    CHECK(r == code);
    CHECK(contains(error.message, text));
  };
  FileBuilder f = FileBuilder::standard();
  SECTION("rate 0, negative, NaN, infinite") {
    f.find("INFO")->payload = FileBuilder::info(0.0, 4, 3);
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "offset 32: INFO rate_hz is 0, must be > 0");
    f.find("INFO")->payload = FileBuilder::info(-60.0, 4, 3);
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "rate_hz is -60");
    f.find("INFO")->payload = FileBuilder::info(std::nan(""), 4, 3);
    expect(f, ROMFACE_ERROR_NOT_FINITE, "rate_hz is nan");
    f.find("INFO")->payload = FileBuilder::info(HUGE_VAL, 4, 3);
    expect(f, ROMFACE_ERROR_NOT_FINITE, "rate_hz is inf");
  }
  SECTION("no frames, no markers") {
    f.find("INFO")->payload = FileBuilder::info(100.0, 0, 3);
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "offset 40: INFO frame_count is 0");
    f.find("INFO")->payload = FileBuilder::info(100.0, 4, 0);
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "offset 48: INFO marker_count is 0");
  }
  SECTION("units and flags") {
    f.find("INFO")->payload = FileBuilder::info(100.0, 4, 3, 0, "in");
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "offset 56: INFO units \"in\"");
    f.find("INFO")->payload = FileBuilder::info(100.0, 4, 3, 0, "mmmmmmmm");  // no NUL
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "INFO units \"mmmmmmmm\"");
    f.find("INFO")->payload = FileBuilder::info(100.0, 4, 3, 0x10);
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "INFO take flags 0x00000010 hold unknown bits");
  }
  SECTION("times decreasing or not finite") {
    f.find("TIME")->payload = FileBuilder::times({0.0, 0.02, 0.01, 0.05});
    // TIME payload at 96 + 8; TIME[2] at +16
    expect(f, ROMFACE_ERROR_INVALID_VALUE,
           "offset 120: TIME[2] = 0.01 s is before TIME[1] = 0.02 s (times must not decrease)");
    f.find("TIME")->payload = FileBuilder::times({0.0, 0.01, std::nan(""), 0.05});
    expect(f, ROMFACE_ERROR_NOT_FINITE, "TIME[2] is nan");
  }
  SECTION("duplicate and empty names") {
    f.find("NAME")->payload = FileBuilder::names({"jaw", "brow_l", "brow_l"});
    // NAME payload at 64 + 8; third name after "jaw\0brow_l\0" (11 bytes)
    expect(f, ROMFACE_ERROR_DUPLICATE_NAME, "offset 83: NAME[2] \"brow_l\" duplicates NAME[1]");
    f.find("NAME")->payload = FileBuilder::names({"jaw", "", "brow_l"});
    expect(f, ROMFACE_ERROR_INVALID_VALUE, "offset 76: NAME[1] is empty");
  }
}

TEST_CASE("take: NULL arguments to the loaders", "[take]") {
  romface_take* take = nullptr;
  romface_error error{};
  CHECK(romface_take_load_memory(nullptr, 10, nullptr, &take, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  const Bytes bytes = FileBuilder::standard().build();
  CHECK(romface_take_load_memory(bytes.data(), bytes.size(), nullptr, nullptr, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_take_load_memory(nullptr, 0, nullptr, &take, &error) == ROMFACE_ERROR_TRUNCATED);
  CHECK(contains(error.message, "<memory>: offset 0"));
  CHECK(romface_take_load_file(nullptr, nullptr, &take, &error) == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_take_load_file("x.take", nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  // No error struct: still the code.
  CHECK(romface_take_load_memory(bytes.data(), 5, nullptr, &take, nullptr) ==
        ROMFACE_ERROR_TRUNCATED);
  REQUIRE(romface_take_load_memory(bytes.data(), bytes.size(), nullptr, &take, nullptr) ==
          ROMFACE_OK);
  romface_take_destroy(take);
  romface_take_destroy(nullptr);
  CHECK(romface_take_save_file(nullptr, "x.take", &error) == ROMFACE_ERROR_INVALID_ARGUMENT);
}

// =================================================================================================
// Creation from a desc
// =================================================================================================

TEST_CASE("take: create() checks its desc and names the culprit", "[take][create]") {
  DescData d(4, 10);
  romface_take* take = nullptr;
  romface_error error{};
  auto expect = [&](romface_result code, const std::string& text) {
    const romface_result r = romface_take_create(&d.desc, &take, &error);
    INFO(error.message);
    CHECK(r == code);
    CHECK(error.code == code);
    CHECK(take == nullptr);
    CHECK(contains(error.message, text));
    d.refresh();
  };
  SECTION("duplicate names") {
    d.names[3] = "marker_1";
    d.refresh();
    expect(ROMFACE_ERROR_DUPLICATE_NAME,
           "take desc: marker_names[3]: \"marker_1\" duplicates marker_names[1]");
  }
  SECTION("empty or NULL name") {
    d.names[2] = "";
    d.refresh();
    expect(ROMFACE_ERROR_INVALID_VALUE, "marker_names[2]: name is empty");
    d.name_ptrs[1] = nullptr;
    expect(ROMFACE_ERROR_INVALID_ARGUMENT, "marker_names[1]: name is NULL");
  }
  SECTION("decreasing or non-finite times") {
    d.times[6] = d.times[5] - 0.001;
    d.refresh();
    expect(ROMFACE_ERROR_INVALID_VALUE, "times[6]:");
    CHECK(contains(error.message, "is before times[5]"));
    d.times[6] = std::nan("");
    d.refresh();
    expect(ROMFACE_ERROR_NOT_FINITE, "times[6]: time is nan");
  }
  SECTION("rate") {
    d.desc.rate_hz = 0.0;
    expect(ROMFACE_ERROR_INVALID_VALUE, "rate_hz: rate_hz is 0, must be > 0");
    d.desc.rate_hz = -1.0;
    expect(ROMFACE_ERROR_INVALID_VALUE, "rate_hz is -1");
    d.desc.rate_hz = HUGE_VAL;
    expect(ROMFACE_ERROR_NOT_FINITE, "rate_hz is inf");
  }
  SECTION("without times, a rate so small that frame / rate_hz is not finite") {
    d.desc.times = nullptr;
    d.desc.rate_hz = 1e-310;
    expect(ROMFACE_ERROR_INVALID_VALUE,
           "take desc: rate_hz: rate_hz 1e-310 is too small: frame 9's time (frame / rate_hz) is "
           "not finite");
    // With times given, the rate is only nominal.
    d.desc.rate_hz = 1e-310;
    TakeHandle fine{create(d.desc)};
    CHECK(romface_take_frame_time(fine.take, 9) == d.times[9]);
  }
  SECTION("units") {
    d.desc.units = "inch";
    expect(ROMFACE_ERROR_INVALID_VALUE, "units: units \"inch\" must be \"mm\", \"cm\" or \"m\"");
    d.desc.units = "MM";
    expect(ROMFACE_ERROR_INVALID_VALUE, "(did you mean \"mm\"?)");
    d.desc.units = "";
    expect(ROMFACE_ERROR_INVALID_VALUE, "units \"\"");
  }
  SECTION("counts, arrays, flags") {
    d.desc.frame_count = 0;
    expect(ROMFACE_ERROR_INVALID_VALUE, "frame_count: frame_count is 0");
    d.desc.marker_count = 0;
    expect(ROMFACE_ERROR_INVALID_VALUE, "marker_count: marker_count is 0");
    d.desc.markers = nullptr;
    expect(ROMFACE_ERROR_INVALID_ARGUMENT, "markers is NULL");
    d.desc.marker_names = nullptr;
    expect(ROMFACE_ERROR_INVALID_ARGUMENT, "marker_names is NULL");
    d.desc.flags = 0x8;
    expect(ROMFACE_ERROR_INVALID_VALUE, "flags: flags 0x00000008 hold unknown bits");
  }
  SECTION("sizes the format cannot hold (checked before anything is read)") {
    d.desc.times = nullptr;
    d.desc.frame_count = std::numeric_limits<size_t>::max() / 2;
    expect(ROMFACE_ERROR_INVALID_VALUE, "exceed the format's 4 GiB chunk limit");
    d.desc.times = nullptr;
    d.desc.frame_count = 200000000;  // 200M frames x 4 markers x 12 bytes > 4 GiB
    expect(ROMFACE_ERROR_INVALID_VALUE, "200000000 frames x 4 markers");
  }
  SECTION("NULL desc or out pointer") {
    CHECK(romface_take_create(nullptr, &take, &error) == ROMFACE_ERROR_INVALID_ARGUMENT);
    CHECK(romface_take_create(&d.desc, nullptr, &error) == ROMFACE_ERROR_INVALID_ARGUMENT);
  }
}

TEST_CASE("take: create() defaults: times i / rate, units mm", "[take][create]") {
  DescData d(2, 5, 50.0);
  d.desc.times = nullptr;
  d.desc.units = nullptr;
  TakeHandle take{create(d.desc)};
  for (size_t f = 0; f < 5; ++f) CHECK(romface_take_frame_time(take.take, f) == static_cast<double>(f) / 50.0);
  CHECK(romface_take_duration(take.take) == 4 / 50.0);
  CHECK(std::string(romface_take_units(take.take)) == "mm");
  CHECK(romface_take_flags(take.take) == 0);
  CHECK(std::isnan(romface_take_frame_time(take.take, 5)));
  CHECK(romface_take_frame_markers(take.take, 5) == nullptr);
  CHECK(romface_take_marker_name(take.take, 2) == nullptr);
  // The take copies the desc: changing the arrays afterwards changes nothing.
  const float before = romface_take_frame_markers(take.take, 0)[0];
  d.markers[0] += 1.0f;
  d.names[0] = "changed";
  CHECK(romface_take_frame_markers(take.take, 0)[0] == before);
  CHECK(std::string(romface_take_marker_name(take.take, 0)) == "marker_0");
}

TEST_CASE("take: queries on NULL are harmless", "[take]") {
  CHECK(romface_take_marker_count(nullptr) == 0);
  CHECK(romface_take_frame_count(nullptr) == 0);
  CHECK(romface_take_marker_name(nullptr, 0) == nullptr);
  CHECK(romface_take_marker_index(nullptr, "a") == -1);
  CHECK(romface_take_rate_hz(nullptr) == 0.0);
  CHECK(romface_take_duration(nullptr) == 0.0);
  CHECK(romface_take_units(nullptr) == nullptr);
  CHECK(romface_take_flags(nullptr) == 0);
  CHECK(romface_take_frame_markers(nullptr, 0) == nullptr);
  CHECK(std::isnan(romface_take_frame_time(nullptr, 0)));
  float out[3];
  CHECK(romface_take_sample(nullptr, 0.0, out, 1) == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_take_bind_rig(nullptr, nullptr, nullptr) == 0);
}

// =================================================================================================
// Sampling
// =================================================================================================

TEST_CASE("take: sample() at frames, between them, outside, with gaps", "[take][sample]") {
  DescData d(3, 4);
  d.times = {1.0, 1.5, 2.5, 3.0};  // irregular
  for (size_t f = 0; f < 4; ++f)
    for (size_t m = 0; m < 3; ++m)
      for (size_t k = 0; k < 3; ++k)
        d.at(f, m, k) = static_cast<float>(10 * f + m) + 0.25f * static_cast<float>(k);
  d.at(1, 1, 2) = kNaN;  // marker 1 missing at frame 1 (only z: the marker counts as missing)
  d.at(3, 2, 0) = kNaN;  // marker 2 missing at the last frame
  d.refresh();
  TakeHandle take{create(d.desc)};
  float out[9];

  SECTION("exactly on a frame: that frame, bit for bit") {
    for (size_t f = 0; f < 4; ++f) {
      REQUIRE(romface_take_sample(take.take, d.times[f], out, 3) == ROMFACE_OK);
      const float* frame = romface_take_frame_markers(take.take, f);
      for (size_t i = 0; i < 9; ++i) {
        const bool missing = std::isnan(frame[3 * (i / 3)]) || std::isnan(frame[3 * (i / 3) + 1]) ||
                             std::isnan(frame[3 * (i / 3) + 2]);
        if (missing)
          CHECK(std::isnan(out[i]));
        else
          CHECK(same_bits(out[i], frame[i]));
      }
    }
    // Frame 2 has everything, even though its neighbours miss markers 1 (frame 1) and 2 (frame 3).
    REQUIRE(romface_take_sample(take.take, 2.5, out, 3) == ROMFACE_OK);
    CHECK(out[3] == 21.0f);
    CHECK(out[6] == 22.0f);
  }
  SECTION("halfway: the mean") {
    REQUIRE(romface_take_sample(take.take, 2.0, out, 3) == ROMFACE_OK);  // frames 1 and 2
    CHECK(out[0] == 15.0f);
    CHECK(out[1] == 15.25f);
    CHECK(out[2] == 15.5f);
    CHECK(std::isnan(out[3]));  // marker 1 missing in frame 1
    CHECK(std::isnan(out[4]));
    CHECK(std::isnan(out[5]));
    CHECK(out[6] == 17.0f);
    REQUIRE(romface_take_sample(take.take, 1.125, out, 3) == ROMFACE_OK);  // quarter of 0-1
    CHECK(out[0] == Approx(2.5f));
  }
  SECTION("outside the range: clamped to the first or last frame") {
    REQUIRE(romface_take_sample(take.take, -100.0, out, 3) == ROMFACE_OK);
    CHECK(out[0] == 0.0f);
    CHECK(out[8] == 2.5f);
    REQUIRE(romface_take_sample(take.take, -HUGE_VAL, out, 3) == ROMFACE_OK);
    CHECK(out[0] == 0.0f);
    REQUIRE(romface_take_sample(take.take, 99.0, out, 3) == ROMFACE_OK);
    CHECK(out[0] == 30.0f);
    CHECK(std::isnan(out[6]));  // missing at the last frame
    REQUIRE(romface_take_sample(take.take, HUGE_VAL, out, 3) == ROMFACE_OK);
    CHECK(out[3] == 31.0f);
  }
  SECTION("a neighbour missing: NaN in the whole interval") {
    for (double t : {2.51, 2.75, 2.99}) {
      REQUIRE(romface_take_sample(take.take, t, out, 3) == ROMFACE_OK);
      CHECK(std::isnan(out[6]));
      CHECK(!std::isnan(out[3]));
    }
  }
  SECTION("bad calls write nothing") {
    for (float& v : out) v = 7.0f;
    CHECK(romface_take_sample(take.take, 1.0, out, 2) == ROMFACE_ERROR_BUFFER_TOO_SMALL);
    CHECK(romface_take_sample(take.take, std::nan(""), out, 3) == ROMFACE_ERROR_NOT_FINITE);
    CHECK(romface_take_sample(take.take, 1.0, nullptr, 3) == ROMFACE_ERROR_INVALID_ARGUMENT);
    for (float v : out) CHECK(v == 7.0f);
  }
}

TEST_CASE("take: sample() over many irregular frames matches a linear search", "[take][sample]") {
  DescData d(2, 500);
  double t = -3.0;
  uint32_t rng = 12345;
  for (size_t f = 0; f < 500; ++f) {
    rng = rng * 1664525u + 1013904223u;
    const uint32_t step = rng >> 28;  // 0..15; some zero steps make equal times
    t += step * 0.001;
    d.times[f] = t;
  }
  d.refresh();
  TakeHandle take{create(d.desc)};
  float out[6];
  for (int i = 0; i <= 2000; ++i) {
    const double q = d.times.front() - 0.1 + (d.times.back() - d.times.front() + 0.2) * i / 2000.0;
    REQUIRE(romface_take_sample(take.take, q, out, 2) == ROMFACE_OK);
    const double c = std::min(std::max(q, d.times.front()), d.times.back());
    size_t lower = 0;
    while (lower + 1 < d.times.size() && d.times[lower + 1] <= c) ++lower;
    float expected;
    if (d.times[lower] == c) {
      expected = d.at(lower, 1, 2);
    } else {
      const double w = (c - d.times[lower]) / (d.times[lower + 1] - d.times[lower]);
      const double a = static_cast<double>(d.at(lower, 1, 2));
      const double b = static_cast<double>(d.at(lower + 1, 1, 2));
      expected = static_cast<float>(a + (b - a) * w);
    }
    INFO("time " << q);
    REQUIRE(out[5] == expected);
  }
}

TEST_CASE("take: sample_remapped() reorders, fills NaN, checks the remap", "[take][sample]") {
  DescData d(3, 2);
  for (size_t f = 0; f < 2; ++f)
    for (size_t m = 0; m < 3; ++m)
      for (size_t k = 0; k < 3; ++k) d.at(f, m, k) = static_cast<float>(100 * f + 10 * m + k);
  d.refresh();
  TakeHandle take{create(d.desc)};
  const double middle = (d.times[0] + d.times[1]) / 2;
  const int32_t remap[4] = {2, -1, 0, 2};
  float out[12];
  REQUIRE(romface_take_sample_remapped(take.take, middle, remap, out, 4) == ROMFACE_OK);
  CHECK(out[0] == 70.0f);
  CHECK(out[2] == 72.0f);
  CHECK(std::isnan(out[3]));
  CHECK(std::isnan(out[5]));
  CHECK(out[6] == 50.0f);
  CHECK(out[9] == 70.0f);
  // Fewer slots than the take has markers is fine.
  REQUIRE(romface_take_sample_remapped(take.take, d.times[1], remap, out, 1) == ROMFACE_OK);
  CHECK(out[0] == 120.0f);
  // An index beyond the take: rejected, nothing written.
  for (float& v : out) v = 7.0f;
  const int32_t bad[2] = {0, 3};
  CHECK(romface_take_sample_remapped(take.take, middle, bad, out, 2) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_take_sample_remapped(take.take, middle, nullptr, out, 2) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_take_sample_remapped(take.take, std::nan(""), remap, out, 2) ==
        ROMFACE_ERROR_NOT_FINITE);
  for (float v : out) CHECK(v == 7.0f);
  CHECK(romface_take_sample_remapped(take.take, middle, nullptr, nullptr, 0) == ROMFACE_OK);
}

// =================================================================================================
// Atomic saving
// =================================================================================================

TEST_CASE("take: save_file into a missing folder fails with IO and leaves nothing", "[take][file]") {
  const fs::path dir = scratch("save_missing");
  DescData d(2, 3);
  TakeHandle take{create(d.desc)};
  const fs::path path = dir / "no_such_folder" / "jaw.take";
  romface_error error{};
  CHECK(romface_take_save_file(take.take, path.string().c_str(), &error) == ROMFACE_ERROR_IO);
  CHECK(error.code == ROMFACE_ERROR_IO);
  CHECK(contains(error.message, path.string()));
  CHECK(contains(error.message, "No such file or directory"));
  CHECK(!fs::exists(path));
  CHECK(!fs::exists(dir / "no_such_folder"));
  CHECK(fs::is_empty(dir));
}

TEST_CASE("take: save_file replaces an existing file whole", "[take][file]") {
  const fs::path dir = scratch("save_replace");
  const fs::path path = dir / "jaw.take";
  write_bytes(path, Bytes(100000, 0xCD));  // larger than the new take
  DescData d(3, 5);
  TakeHandle take{create(d.desc)};
  romface_error error{};
  INFO(error.message);
  REQUIRE(romface_take_save_file(take.take, path.string().c_str(), &error) == ROMFACE_OK);
  CHECK(read_bytes(path) == save(take.take));
  // Saving again over it (the same path twice) still leaves exactly one file.
  REQUIRE(romface_take_save_file(take.take, path.string().c_str(), &error) == ROMFACE_OK);
  size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) entries += entry.path() == path ? 1 : 100;
  CHECK(entries == 1);
}

TEST_CASE("take: a save that cannot rename removes its temporary file", "[take][file]") {
  const fs::path dir = scratch("save_rename");
  const fs::path path = dir / "jaw.take";
  fs::create_directories(path / "inside");  // the target is a non-empty folder: rename fails
  DescData d(2, 2);
  TakeHandle take{create(d.desc)};
  romface_error error{};
  CHECK(romface_take_save_file(take.take, path.string().c_str(), &error) == ROMFACE_ERROR_IO);
  CHECK(contains(error.message, "cannot rename"));
  CHECK(contains(error.message, path.string() + ".tmp."));
  CHECK(fs::is_directory(path / "inside"));
  size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    (void)entry;
    ++entries;
  }
  CHECK(entries == 1);  // only the folder: the temporary file is gone
}

// =================================================================================================
// Memory: one allocation per take, through the desc's allocator
// =================================================================================================

namespace {
struct Counter {
  int allocations = 0;
  int frees = 0;
  size_t live_bytes = 0;
  size_t last_size = 0;
  bool fail = false;
};
void* counting_allocate(size_t size, size_t alignment, void* user) {
  Counter* c = static_cast<Counter*>(user);
  // CHECK, not REQUIRE: an exception must not unwind through the library.
  CHECK(alignment > 0);
  CHECK((alignment & (alignment - 1)) == 0);
  CHECK(alignment <= 64);
  if (c->fail) return nullptr;
  ++c->allocations;
  c->live_bytes += size;
  c->last_size = size;
  void* block = std::aligned_alloc(64, (size + 63) / 64 * 64);
  return block;
}
void counting_deallocate(void* ptr, void* user) {
  Counter* c = static_cast<Counter*>(user);
  ++c->frees;
  c->live_bytes -= c->last_size;
  std::free(ptr);
}
}  // namespace

TEST_CASE("take: exactly one allocation per take, freed on destroy", "[take][memory]") {
  Counter counter;
  const romface_allocator allocator{counting_allocate, counting_deallocate, &counter};
  DescData d(6, 50);
  d.desc.allocator = allocator;
  romface_error error{};

  romface_take* created = nullptr;
  REQUIRE(romface_take_create(&d.desc, &created, &error) == ROMFACE_OK);
  CHECK(counter.allocations == 1);
  CHECK(counter.last_size >= 50 * 6 * 3 * sizeof(float) + 50 * sizeof(double));
  const Bytes bytes = save(created);
  CHECK(counter.allocations == 1);  // saving allocates nothing through the hook
  romface_take_destroy(created);
  CHECK(counter.frees == 1);
  CHECK(counter.live_bytes == 0);

  romface_load_desc load_desc{};
  load_desc.allocator = allocator;
  romface_take* loaded = nullptr;
  REQUIRE(romface_take_load_memory(bytes.data(), bytes.size(), &load_desc, &loaded, &error) ==
          ROMFACE_OK);
  CHECK(counter.allocations == 2);
  float out[18];
  for (int i = 0; i < 100; ++i) REQUIRE(romface_take_sample(loaded, 0.3 + i * 0.001, out, 6) == ROMFACE_OK);
  CHECK(counter.allocations == 2);  // sampling allocates nothing
  romface_take_destroy(loaded);
  CHECK(counter.frees == 2);

  const fs::path path = scratch("memory") / "counted.take";
  write_bytes(path, bytes);
  REQUIRE(romface_take_load_file(path.string().c_str(), &load_desc, &loaded, &error) == ROMFACE_OK);
  CHECK(counter.allocations == 3);
  romface_take_destroy(loaded);
  CHECK(counter.frees == 3);
  CHECK(counter.live_bytes == 0);

  // A file that fails validation allocates nothing through the hook.
  Bytes broken = bytes;
  broken[60] ^= 1;
  CHECK(romface_take_load_memory(broken.data(), broken.size(), &load_desc, &loaded, &error) ==
        ROMFACE_ERROR_CORRUPT_DATA);
  CHECK(counter.allocations == 3);
}

TEST_CASE("take: a failing allocator gives OUT_OF_MEMORY", "[take][memory]") {
  Counter counter;
  counter.fail = true;
  DescData d(2, 2);
  d.desc.allocator = romface_allocator{counting_allocate, counting_deallocate, &counter};
  romface_take* take = nullptr;
  romface_error error{};
  CHECK(romface_take_create(&d.desc, &take, &error) == ROMFACE_ERROR_OUT_OF_MEMORY);
  CHECK(take == nullptr);
  CHECK(contains(error.message, "2 frames x 2 markers"));
  romface_load_desc load_desc{};
  load_desc.allocator = d.desc.allocator;
  const Bytes bytes = FileBuilder::standard().build();
  CHECK(romface_take_load_memory(bytes.data(), bytes.size(), &load_desc, &take, &error) ==
        ROMFACE_ERROR_OUT_OF_MEMORY);
  CHECK(take == nullptr);
  CHECK(counter.frees == 0);
}

TEST_CASE("romface_crc32 is zlib's CRC-32, continuable, and NULL-safe") {
  const char* text = "123456789";
  CHECK(romface_crc32(0, text, 9) == 0xCBF43926u);
  CHECK(romface_crc32(0, text, 0) == 0u);
  CHECK(romface_crc32(0x1234u, nullptr, 5) == 0x1234u);
  // Any split gives the CRC of the whole (the 8-byte fast path and the byte tail agree).
  std::vector<unsigned char> bytes(1000);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<unsigned char>(i * 131u + 7u);
  const uint32_t whole = romface_crc32(0, bytes.data(), bytes.size());
  for (size_t split : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(9), size_t(500), size_t(999)})
    CHECK(romface_crc32(romface_crc32(0, bytes.data(), split), bytes.data() + split, bytes.size() - split) ==
          whole);
  // A bit-at-a-time reference.
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  CHECK(whole == ~c);
}
