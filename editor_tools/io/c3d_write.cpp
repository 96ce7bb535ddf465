// C3D writer: a take's 3D points as an Intel, float-storage C3D file (see c3d.h for what is
// written; the byte layout is c3d.org's "The C3D File Format User Guide").
//
// The file: block 1 the header, blocks 2.. the parameter section (groups POINT, ANALOG,
// MANUFACTURER and, past frame 65,535, TRIAL), then the data section from the next block: per
// frame, per point X, Y, Z and the residual word as little-endian floats, the last block padded
// with zeros. Nothing of the take is held twice: the header and parameters are built in memory
// (a few KB), the frames are converted a chunk at a time.
#include "c3d.h"

#include <romface/romface.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

namespace romface::tools {

namespace {

constexpr std::size_t kBlock = 512;
constexpr unsigned char kKey = 0x50;                 // header byte 2 / parameter section byte 2
constexpr unsigned char kIntel = 84;                 // parameter section byte 4: 83 + 1 (Intel)
constexpr std::size_t kMaxLabelsPerParameter = 255;  // LABELS' second dimension is one byte
constexpr std::size_t kMaxRecord = 32767;            // a record's offset word is a signed int16
constexpr std::size_t kMaxParameterBlocks = 255;     // parameter section byte 3
constexpr float kPresentResidual = 0.0f;             // "valid, processed" (no camera mask)
constexpr float kMissingResidual = -1.0f;            // "invalid point"
constexpr std::size_t kChunkBytes = 256 * 1024;      // frame data handed to the sink at a time

void put_u16(std::string& out, std::uint16_t value) {
  out += static_cast<char>(value & 0xff);
  out += static_cast<char>(value >> 8);
}

void put_f32(std::string& out, float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 4; ++i) out += static_cast<char>((bits >> (8 * i)) & 0xff);
}

void set_u16(std::string& out, std::size_t at, std::uint16_t value) {
  out[at] = static_cast<char>(value & 0xff);
  out[at + 1] = static_cast<char>(value >> 8);
}

void set_f32(std::string& out, std::size_t at, float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 4; ++i)
    out[at + static_cast<std::size_t>(i)] = static_cast<char>((bits >> (8 * i)) & 0xff);
}

void put_f32_raw(unsigned char* at, float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  at[0] = static_cast<unsigned char>(bits);
  at[1] = static_cast<unsigned char>(bits >> 8);
  at[2] = static_cast<unsigned char>(bits >> 16);
  at[3] = static_cast<unsigned char>(bits >> 24);
}

// One parameter: type -1 char, 1 byte, 2 int16, 4 float; dims (first fastest); data as stored.
struct Parameter {
  std::string name;
  signed char type = 2;
  std::vector<std::size_t> dims;
  std::string data;
  std::string description;
};

struct Group {
  std::string name;
  signed char id = 1;  // positive; the group record stores -id
  std::string description;
  std::vector<Parameter> parameters;
};

Parameter int16_parameter(const std::string& name, std::uint16_t value,
                          const std::string& description) {
  Parameter p{name, 2, {}, {}, description};
  put_u16(p.data, value);
  return p;
}

Parameter float_parameter(const std::string& name, float value, const std::string& description) {
  Parameter p{name, 4, {}, {}, description};
  put_f32(p.data, value);
  return p;
}

Parameter string_parameter(const std::string& name, const std::string& value,
                           const std::string& description) {
  return Parameter{name, -1, {value.size()}, value, description};
}

// A 32-bit frame number as two int16 words: low word, high word (TRIAL:ACTUAL_*_FIELD).
Parameter field_parameter(const std::string& name, std::uint32_t value,
                          const std::string& description) {
  Parameter p{name, 2, {2}, {}, description};
  put_u16(p.data, static_cast<std::uint16_t>(value & 0xffff));
  put_u16(p.data, static_cast<std::uint16_t>(value >> 16));
  return p;
}

// A [width, count] char array of strings[first, first + count), each padded with spaces.
Parameter strings_parameter(const std::string& name, const std::vector<std::string>& strings,
                            std::size_t first, std::size_t count, std::size_t width,
                            const std::string& description) {
  Parameter p{name, -1, {width, count}, {}, description};
  p.data.reserve(width * count);
  for (std::size_t i = first; i < first + count; ++i) {
    p.data += strings[i];
    p.data.append(width - strings[i].size(), ' ');
  }
  return p;
}

// The bytes of a record after its offset word.
std::string record_body(const Group& group) {
  std::string body;
  body += static_cast<char>(group.description.size());
  body += group.description;
  return body;
}

std::string record_body(const Parameter& p) {
  std::string body;
  body += static_cast<char>(p.type);
  body += static_cast<char>(p.dims.size());
  for (std::size_t d : p.dims) body += static_cast<char>(d);
  body += p.data;
  body += static_cast<char>(p.description.size());
  body += p.description;
  return body;
}

void put_record(std::string& out, const std::string& name, signed char id, const std::string& body,
                bool last) {
  out += static_cast<char>(name.size());
  out += static_cast<char>(id);
  out += name;
  put_u16(out, last ? 0 : static_cast<std::uint16_t>(2 + body.size()));
  out += body;
}

// The parameter section, padded to whole blocks; false (with error) when it does not fit.
bool parameter_section(const std::vector<Group>& groups, std::string& out, std::string& error) {
  struct Record {
    const std::string* name;
    signed char id;
    std::string body;
  };
  std::vector<Record> records;
  for (const Group& group : groups) {
    records.push_back({&group.name, static_cast<signed char>(-group.id), record_body(group)});
    for (const Parameter& p : group.parameters) {
      records.push_back({&p.name, group.id, record_body(p)});
      if (2 + records.back().body.size() > kMaxRecord) {
        error = "parameter " + group.name + ":" + p.name + " needs " +
                std::to_string(2 + records.back().body.size()) +
                " bytes; a C3D parameter record holds at most 32767";
        return false;
      }
    }
  }
  out.clear();
  out += static_cast<char>(0x01);
  out += static_cast<char>(kKey);
  out += '\0';  // block count, set below
  out += static_cast<char>(kIntel);
  for (std::size_t i = 0; i < records.size(); ++i)
    put_record(out, *records[i].name, records[i].id, records[i].body, i + 1 == records.size());
  const std::size_t blocks = (out.size() + kBlock - 1) / kBlock;
  if (blocks > kMaxParameterBlocks) {
    error = "the parameters (labels and descriptions included) need " + std::to_string(blocks) +
            " blocks of 512 bytes; a C3D parameter section holds at most 255";
    return false;
  }
  out[2] = static_cast<char>(blocks);
  out.resize(blocks * kBlock, '\0');
  return true;
}

std::string version_text() {
  const std::uint32_t v = romface_version();
  return std::to_string(v >> 16) + "." + std::to_string((v >> 8) & 0xff) + "." +
         std::to_string(v & 0xff);
}

// The first frame number the file starts at (>= 1).
long first_frame_of(const Take& take, const C3dWriteOptions& options) {
  if (options.first_frame > 0) return options.first_frame;
  if (!take.frame_numbers.empty() && take.frame_numbers[0] >= 1) return take.frame_numbers[0];
  return 1;
}

// What the file will hold, worked out from the take before anything is written.
struct Plan {
  std::size_t frames = 0;
  std::size_t points = 0;
  float rate = 0.0f;
  long first = 1;
  long long last = 0;
  std::vector<std::string> no_descriptions;  // empty descriptions when the take has none
  const std::vector<std::string>* descriptions = nullptr;
  std::size_t label_width = 1;
  std::size_t description_width = 1;
  std::size_t per_parameter = 0;  // labels (and descriptions) per LABELS / LABELS2 / ... parameter
  float scale = -1.0f;
};

// The counts, the rate, the positions' size and the frame numbers a C3D can store.
bool check_take(const Take& take, const C3dWriteOptions& options, Plan& plan, std::string& error) {
  const std::size_t frames = take.frame_count();
  const std::size_t points = take.marker_count();
  if (points == 0) {
    error = "the take has no markers: a C3D needs at least one 3D point";
    return false;
  }
  if (frames == 0) {
    error = "the take has no frames: a C3D needs at least one";
    return false;
  }
  if (points > 0xffff) {
    error = std::to_string(points) + " markers: a C3D holds at most 65535 3D points";
    return false;
  }
  const float rate = static_cast<float>(take.data_rate_hz);
  if (!(take.data_rate_hz > 0.0) || !std::isfinite(rate) || !(rate > 0.0f)) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", take.data_rate_hz);
    error = std::string("frame rate ") + text +
            " Hz is not a positive rate a C3D can store (32-bit float)";
    return false;
  }
  if (take.positions.size() != frames * points * 3) {
    error = "the take holds " + std::to_string(take.positions.size()) +
            " coordinates, not frames x markers x 3 = " + std::to_string(frames * points * 3);
    return false;
  }
  const long first = first_frame_of(take, options);
  const long long last = static_cast<long long>(first) + static_cast<long long>(frames) - 1;
  if (last > std::numeric_limits<std::int32_t>::max()) {
    error = "the last frame number " + std::to_string(last) +
            " is past 2147483647 (TRIAL:ACTUAL_END_FIELD)";
    return false;
  }
  plan.frames = frames;
  plan.points = points;
  plan.rate = rate;
  plan.first = first;
  plan.last = last;
  return true;
}

// Labels and descriptions: their widths, and how many fit one parameter (LABELS, LABELS2, ...).
bool plan_strings(const Take& take, Plan& plan, std::string& error) {
  const std::size_t points = plan.points;
  const bool described = take.marker_descriptions.size() == points;
  plan.no_descriptions.assign(described ? 0 : points, std::string());
  plan.descriptions = described ? &take.marker_descriptions : &plan.no_descriptions;
  const std::vector<std::string>& descriptions = *plan.descriptions;
  for (std::size_t m = 0; m < points; ++m) {
    for (const auto* text : {&take.marker_names[m], &descriptions[m]}) {
      if (text->size() > 255) {
        error = "marker " + std::to_string(m + 1) + " \"" + take.marker_names[m].substr(0, 40) +
                (take.marker_names[m].size() > 40 ? "..." : "") + "\": its " +
                (text == &take.marker_names[m] ? "name" : "description") + " is " +
                std::to_string(text->size()) + " bytes; a C3D string holds at most 255";
        return false;
      }
    }
    plan.label_width = std::max(plan.label_width, take.marker_names[m].size());
    plan.description_width = std::max(plan.description_width, descriptions[m].size());
  }
  // A record is at most 32767 bytes: long strings leave fewer than 255 per parameter.
  const std::size_t overhead = 64;
  plan.per_parameter = std::min({kMaxLabelsPerParameter, (kMaxRecord - overhead) / plan.label_width,
                                 (kMaxRecord - overhead) / plan.description_width});
  return true;
}

// The scale: negative for float storage; its size is what integer storage would need
// (the largest coordinate / 32000), as the user guide asks, so a converter to integers can
// use it. Coordinates are stored as they are: the reader does not apply the scale to floats.
bool plan_scale(const Take& take, Plan& plan, std::string& error) {
  const std::size_t points = plan.points;
  double largest = 0.0;
  for (std::size_t f = 0; f < plan.frames; ++f) {
    const double* row = take.positions.data() + f * points * 3;
    for (std::size_t m = 0; m < points; ++m) {
      const double* p = row + m * 3;
      if (std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2])) continue;
      for (int c = 0; c < 3; ++c) {
        const float stored = static_cast<float>(p[c]);
        if (!std::isfinite(stored)) {
          char text[64];
          std::snprintf(text, sizeof text, "%g", p[c]);
          error = "marker \"" + take.marker_names[m] + "\", frame " +
                  std::to_string(take.frame_numbers[f]) + " (row " + std::to_string(f + 1) +
                  "): " + "XYZ"[c] + " = " + text + " does not fit a 32-bit float";
          return false;
        }
        // From the stored floats: a take read back from this file gets the same scale.
        largest = std::max(largest, static_cast<double>(std::abs(stored)));
      }
    }
  }
  float scale = -static_cast<float>(largest / 32000.0);
  if (!(scale < 0.0f) || !std::isnormal(scale)) scale = -1.0f;
  plan.scale = scale;
  return true;
}

// The groups POINT, ANALOG, MANUFACTURER and, past frame 65,535, TRIAL.
std::vector<Group> build_groups(const Take& take, const Plan& plan, std::uint16_t data_start) {
  const std::size_t points = plan.points;
  const std::uint16_t frames_word =
      plan.frames <= 0xffff ? static_cast<std::uint16_t>(plan.frames) : 0xffff;
  std::vector<Group> groups;
  Group point{"POINT", 1, "3-D point parameters", {}};
  point.parameters.push_back(int16_parameter("USED", static_cast<std::uint16_t>(points),
                                             "Number of 3-D points per frame"));
  point.parameters.push_back(int16_parameter(
      "FRAMES", frames_word, "Number of frames (65535: see TRIAL:ACTUAL_START_FIELD/END_FIELD)"));
  point.parameters.push_back(int16_parameter("DATA_START", data_start,
                                             "Number of the first block of 3-D and analog data"));
  point.parameters.push_back(
      float_parameter("SCALE", plan.scale, "3-D scale factor (negative: float storage)"));
  point.parameters.push_back(float_parameter("RATE", plan.rate, "3-D frame rate in Hz"));
  point.parameters.push_back(string_parameter("UNITS", unit_name(take.units), "3-D units"));
  for (std::size_t k = 0, first_label = 0; first_label < points;
       ++k, first_label += plan.per_parameter) {
    const std::size_t count = std::min(plan.per_parameter, points - first_label);
    const std::string suffix = k == 0 ? "" : std::to_string(k + 1);
    point.parameters.push_back(strings_parameter("LABELS" + suffix, take.marker_names, first_label,
                                                 count, plan.label_width, "3-D point labels"));
    point.parameters.push_back(strings_parameter("DESCRIPTIONS" + suffix, *plan.descriptions,
                                                 first_label, count, plan.description_width,
                                                 "3-D point descriptions"));
  }
  groups.push_back(std::move(point));
  Group analog{"ANALOG", 2, "Analog data parameters", {}};
  analog.parameters.push_back(int16_parameter("USED", 0, "Number of analog channels"));
  analog.parameters.push_back(float_parameter("RATE", plan.rate, "Analog sample rate in Hz"));
  groups.push_back(std::move(analog));
  Group manufacturer{"MANUFACTURER", 3, "Software that wrote the file", {}};
  manufacturer.parameters.push_back(string_parameter("COMPANY", "romface", "Company"));
  manufacturer.parameters.push_back(string_parameter("SOFTWARE", "romface", "Software"));
  manufacturer.parameters.push_back(
      string_parameter("VERSION", version_text(), "Software version"));
  groups.push_back(std::move(manufacturer));
  if (plan.last > 0xffff) {
    Group trial{"TRIAL", 4, "Trial parameters", {}};
    trial.parameters.push_back(field_parameter("ACTUAL_START_FIELD",
                                               static_cast<std::uint32_t>(plan.first),
                                               "First frame (low word, high word)"));
    trial.parameters.push_back(field_parameter("ACTUAL_END_FIELD",
                                               static_cast<std::uint32_t>(plan.last),
                                               "Last frame (low word, high word)"));
    groups.push_back(std::move(trial));
  }
  return groups;
}

// The header block (block 1).
std::string build_header(const Plan& plan, std::uint16_t data_start) {
  std::string header(kBlock, '\0');
  header[0] = 2;  // the parameter section's block
  header[1] = static_cast<char>(kKey);
  set_u16(header, 2, static_cast<std::uint16_t>(plan.points));  // word 2
  set_u16(header, 4, 0);                                        // word 3
  set_u16(header, 6,
          static_cast<std::uint16_t>(std::min<long long>(plan.first, 0xffff)));            // word 4
  set_u16(header, 8, static_cast<std::uint16_t>(std::min<long long>(plan.last, 0xffff)));  // word 5
  set_u16(header, 10, 0);                                                                  // word 6
  set_f32(header, 12, plan.scale);  // words 7-8
  set_u16(header, 16, data_start);  // word 9
  set_u16(header, 18, 0);           // word 10
  set_f32(header, 20, plan.rate);   // words 11-12
  // Words 148-150 (label/range section, 4-character events) and 151 (events) stay 0.
  return header;
}

// The data section a chunk of frames at a time, the last block padded with zeros.
bool write_frames(const Take& take, const Plan& plan,
                  const std::function<bool(const void*, std::size_t)>& sink, std::string& error) {
  const std::size_t frames = plan.frames;
  const std::size_t points = plan.points;
  const std::size_t frame_bytes = points * 16;
  const std::size_t frames_per_chunk = std::max<std::size_t>(1, kChunkBytes / frame_bytes);
  std::vector<unsigned char> chunk(std::min(frames, frames_per_chunk) * frame_bytes);
  for (std::size_t from = 0; from < frames; from += frames_per_chunk) {
    const std::size_t to = std::min(frames, from + frames_per_chunk);
    unsigned char* at = chunk.data();
    for (std::size_t f = from; f < to; ++f) {
      const double* row = take.positions.data() + f * points * 3;
      for (std::size_t m = 0; m < points; ++m, at += 16) {
        const double* p = row + m * 3;
        if (std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2])) {
          put_f32_raw(at, 0.0f);
          put_f32_raw(at + 4, 0.0f);
          put_f32_raw(at + 8, 0.0f);
          put_f32_raw(at + 12, kMissingResidual);
        } else {
          put_f32_raw(at, static_cast<float>(p[0]));
          put_f32_raw(at + 4, static_cast<float>(p[1]));
          put_f32_raw(at + 8, static_cast<float>(p[2]));
          put_f32_raw(at + 12, kPresentResidual);
        }
      }
    }
    if (!sink(chunk.data(), static_cast<std::size_t>(at - chunk.data()))) {
      error = "write failed";
      return false;
    }
  }
  const std::size_t tail = (frames * frame_bytes) % kBlock;
  if (tail != 0) {
    const std::string padding(kBlock - tail, '\0');
    if (!sink(padding.data(), padding.size())) {
      error = "write failed";
      return false;
    }
  }
  return true;
}

}  // namespace

namespace {

// "0.5 s, not 0 s".
std::string seconds_not(double a, double b) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%g s, not %g s", a, b);
  return buffer;
}

}  // namespace

std::vector<std::string> c3d_write_losses(const Take& take, const C3dWriteOptions& options) {
  std::vector<std::string> out;
  const std::size_t frames = take.frame_count();
  if (frames == 0 || !(take.data_rate_hz > 0.0)) return out;
  const long first = first_frame_of(take, options);
  if (take.frame_numbers[0] < 1 && options.first_frame <= 0)
    out.push_back("frame numbers start at " + std::to_string(take.frame_numbers[0]) +
                  "; C3D frames start at 1 (written as " + std::to_string(first) + ".." +
                  std::to_string(first + static_cast<long>(frames) - 1) + ")");
  for (std::size_t f = 1; f < frames; ++f)
    if (take.frame_numbers[f] != take.frame_numbers[0] + static_cast<long>(f)) {
      out.push_back("frame numbers are not consecutive (" + take.frame_place(f) + " is Frame# " +
                    std::to_string(take.frame_numbers[f]) + " after " +
                    std::to_string(take.frame_numbers[f - 1]) +
                    "); C3D numbers the frames on from the first");
      break;
    }
  // More than 1% of a frame off (not the rounding of a Time column written with few decimals).
  const double period = 1.0 / take.data_rate_hz;
  for (std::size_t f = 0; f < frames && f < take.times.size(); ++f) {
    const double expected = static_cast<double>(first + static_cast<long>(f) - 1) * period;
    if (!(std::abs(take.times[f] - expected) <= 0.01 * period)) {
      out.push_back("the take's times are not (frame number - 1) / rate (" + take.frame_place(f) +
                    ": " + seconds_not(take.times[f], expected) +
                    "); C3D keeps no times: they are lost, a reader gives (frame number - 1) / "
                    "rate");
      break;
    }
  }
  std::size_t origin = 0;
  for (std::size_t i = 0; i + 2 < take.positions.size(); i += 3)
    origin +=
        take.positions[i] == 0.0 && take.positions[i + 1] == 0.0 && take.positions[i + 2] == 0.0;
  if (origin > 0)
    out.push_back(std::to_string(origin) +
                  " samples are exactly (0, 0, 0); C3D readers take them for missing (romface: "
                  "unless --keep-origin)");
  for (const std::string& name : take.marker_names)
    if (name.find(':') != std::string::npos) {
      out.push_back("marker \"" + name +
                    "\" has a ':'; C3D readers take the text before it for a subject prefix");
      break;
    }
  return out;
}

bool write_c3d(const Take& take, const std::function<bool(const void*, std::size_t)>& sink,
               std::string& error, const C3dWriteOptions& options) {
  error.clear();
  Plan plan;
  if (!check_take(take, options, plan, error) || !plan_strings(take, plan, error) ||
      !plan_scale(take, plan, error))
    return false;
  // POINT:DATA_START depends on the section's size, which does not depend on its value: build
  // once to measure, then with the value.
  std::string parameters;
  if (!parameter_section(build_groups(take, plan, 0), parameters, error)) return false;
  const std::uint16_t data_start = static_cast<std::uint16_t>(2 + parameters.size() / kBlock);
  if (!parameter_section(build_groups(take, plan, data_start), parameters, error)) return false;

  const std::string header = build_header(plan, data_start);
  if (!sink(header.data(), header.size()) || !sink(parameters.data(), parameters.size())) {
    error = "write failed";
    return false;
  }
  std::string().swap(parameters);
  return write_frames(take, plan, sink, error);
}

bool format_c3d(const Take& take, std::string& out, std::string& error,
                const C3dWriteOptions& options) {
  out.clear();
  const bool ok = write_c3d(
      take,
      [&out](const void* bytes, std::size_t size) {
        out.append(static_cast<const char*>(bytes), size);
        return true;
      },
      error, options);
  if (!ok) out.clear();
  return ok;
}

bool save_c3d(const std::string& path, const Take& take, TakeError& error,
              const C3dWriteOptions& options) {
  return write_file_atomically(
      path,
      [&](const ByteSink& sink, std::string& why) { return write_c3d(take, sink, why, options); },
      error);
}

}  // namespace romface::tools
