// C3D reader. Three steps: the header and the parameter section are decoded into a Layout (what
// the data section holds and how), checked against the file's size; then the data section is
// decoded frame by frame straight into the take's positions. Every read is bounds-checked
// against the bytes actually present: a broken file gives a warning or an error, never a read
// past its end.
#include "c3d.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <unordered_set>
#include <utility>

namespace romface::tools {

namespace {

constexpr std::size_t kBlock = 512;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());

using Processor = C3dInfo::Processor;

// ---------------------------------------------------------------------------------------------
// Numbers in the file's encoding.

std::uint16_t load_u16(const unsigned char* p, Processor processor) {
  if (processor == Processor::mips) return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

std::int16_t load_i16(const unsigned char* p, Processor processor) {
  return static_cast<std::int16_t>(load_u16(p, processor));
}

float bits_to_float(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

float load_f32(const unsigned char* p, Processor processor) {
  switch (processor) {
    case Processor::intel:
      return bits_to_float(std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) |
                           (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24));
    case Processor::mips:
      return bits_to_float((std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
                           (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]));
    case Processor::dec: {
      // VAX F: two little-endian 16-bit words, the first holding sign, exponent (bias 128) and
      // the high mantissa. Swapping the words gives IEEE's bit layout with a value 4x too big
      // (bias 128 vs 127 and the hidden bit at 0.5 vs 1). Exponent 0 is zero (or reserved).
      const std::uint32_t bits = (std::uint32_t(p[1]) << 24) | (std::uint32_t(p[0]) << 16) |
                                 (std::uint32_t(p[3]) << 8) | std::uint32_t(p[2]);
      if ((bits & 0x7F800000u) == 0) return 0.0f;
      return bits_to_float(bits) * 0.25f;
    }
  }
  return 0.0f;
}

std::string hex_byte(unsigned value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "0x%02X", value & 0xFFu);
  return buffer;
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

char upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

std::string to_upper(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = upper(c);
  return out;
}

// Trailing (and leading) spaces and NULs trimmed; text after an embedded NUL dropped.
std::string trim_label(std::string_view text) {
  const std::size_t nul = text.find('\0');
  if (nul != std::string_view::npos) text = text.substr(0, nul);
  auto pad = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!text.empty() && pad(text.back())) text.remove_suffix(1);
  while (!text.empty() && pad(text.front())) text.remove_prefix(1);
  return std::string(text);
}

// Printable form of untrusted text for messages.
std::string printable(std::string_view text, std::size_t limit = 40) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02x", c);
      out += buffer;
    }
  }
  if (text.size() > limit) out += "...";
  return out;
}

// ---------------------------------------------------------------------------------------------
// The parameter section.

struct Parameter {
  int type = 0;                   // -1 char, 1 byte, 2 int16, 4 float
  std::vector<std::size_t> dims;  // first dimension varies fastest
  const unsigned char* data = nullptr;
  std::size_t size = 0;  // bytes of data
  std::string description;

  std::size_t count() const {
    std::size_t n = 1;
    for (std::size_t d : dims) n *= d;
    return n;
  }
};

class Parameters {
 public:
  // group and name upper-case.
  const Parameter* find(std::string_view group, std::string_view name) const {
    const auto it = values_.find(std::make_pair(std::string(group), std::string(name)));
    return it == values_.end() ? nullptr : &it->second;
  }
  bool has_group(std::string_view group) const { return groups_.count(std::string(group)) != 0; }
  void add_group(std::string name) { groups_.insert(std::move(name)); }
  void add(std::string group, std::string name, Parameter parameter) {
    values_.emplace(std::make_pair(std::move(group), std::move(name)), std::move(parameter));
  }
  bool empty() const { return groups_.empty() && values_.empty(); }

  Processor processor = Processor::intel;

  // The first value as an integer (int16 read unsigned when `unsigned16`), nullopt when absent.
  std::optional<double> scalar(std::string_view group, std::string_view name,
                               bool unsigned16 = false, std::size_t index = 0) const {
    const Parameter* p = find(group, name);
    if (!p) return std::nullopt;
    const std::size_t width = static_cast<std::size_t>(std::abs(p->type));
    if (p->type == -1 || width == 0 || (index + 1) * width > p->size) return std::nullopt;
    const unsigned char* at = p->data + index * width;
    switch (p->type) {
      case 1:
        return static_cast<double>(static_cast<signed char>(at[0]));
      case 2:
        return unsigned16 ? static_cast<double>(load_u16(at, processor))
                          : static_cast<double>(load_i16(at, processor));
      case 4:
        return static_cast<double>(load_f32(at, processor));
      default:
        return std::nullopt;
    }
  }

  // A non-negative count (int16 read unsigned; floats truncated), nullopt when absent or not a
  // count (negative, NaN, beyond 32 bits).
  std::optional<std::size_t> count(std::string_view group, std::string_view name,
                                   std::size_t index = 0) const {
    const std::optional<double> v = scalar(group, name, true, index);
    if (!v || !std::isfinite(*v) || *v < 0.0 || *v > 4294967295.0) return std::nullopt;
    return static_cast<std::size_t>(*v);
  }

  // A char parameter as strings: dims [width, count...] give count strings of width chars;
  // one dimension gives one string. Untrimmed.
  std::vector<std::string> strings(std::string_view group, std::string_view name) const {
    std::vector<std::string> out;
    const Parameter* p = find(group, name);
    if (!p || p->type != -1) return out;
    const auto* text = reinterpret_cast<const char*>(p->data);
    if (p->dims.empty()) {
      if (p->size >= 1) out.emplace_back(text, 1);
      return out;
    }
    const std::size_t width = p->dims[0];
    if (p->dims.size() == 1) {
      out.emplace_back(text, std::min(width, p->size));
      return out;
    }
    if (width == 0) {
      // Zero-width strings (Qualisys writes [0, n]): n empty strings. A count no C3D string
      // array can mean (the dimensions of a damaged record) gives none.
      std::size_t count = 1;
      for (std::size_t i = 1; i < p->dims.size() && count <= 65535; ++i) count *= p->dims[i];
      if (count <= 65535) out.assign(count, std::string());
      return out;
    }
    const std::size_t count = p->size / width;
    for (std::size_t i = 0; i < count; ++i) out.emplace_back(text + i * width, width);
    return out;
  }

 private:
  std::map<std::pair<std::string, std::string>, Parameter> values_;
  std::set<std::string> groups_;
};

bool plausible_name(const unsigned char* name, std::size_t length) {
  if (length == 0) return false;
  for (std::size_t i = 0; i < length; ++i) {
    const unsigned char c = name[i];
    if (c < 0x20 || c >= 0x7f) return false;
  }
  return true;
}

// Where a group record's contents (a length byte and the group's description) end, within
// [body, record_end).
std::size_t group_body_end(const unsigned char* file, std::size_t body, std::size_t record_end) {
  if (body >= record_end) return body;
  const std::size_t length = file[body];
  return body + 1 + length <= record_end ? body + 1 + length : body + 1;
}

// Decodes a parameter record's contents in [body, record_end) (type, dimensions, data,
// description) into `parameter`; returns where they end. `complete` false when they are cut
// short or of an unknown type.
std::size_t read_parameter_body(const unsigned char* file, std::size_t body, std::size_t record_end,
                                Parameter& parameter, bool& complete) {
  complete = false;
  if (body + 2 > record_end) return body;
  parameter.type = static_cast<signed char>(file[body]);
  const std::size_t dims = file[body + 1];
  std::size_t at = body + 2;
  if (at + dims > record_end ||
      !(parameter.type == -1 || parameter.type == 1 || parameter.type == 2 || parameter.type == 4))
    return std::min(at + dims, record_end);
  std::size_t elements = 1;
  for (std::size_t d = 0; d < dims; ++d) {
    parameter.dims.push_back(file[at + d]);
    elements *= file[at + d];
  }
  at += dims;
  const std::size_t bytes = elements * static_cast<std::size_t>(std::abs(parameter.type));
  if (at + bytes > record_end) return record_end;
  complete = true;
  parameter.data = file + at;
  parameter.size = bytes;
  at += bytes;
  if (at >= record_end) return at;
  const std::size_t length = file[at];
  if (at + 1 + length <= record_end)
    parameter.description.assign(reinterpret_cast<const char*>(file + at + 1), length);
  return std::min(at + 1 + length, record_end);
}

// What a walk of the parameter section found: parameters (filed under their group once every
// group is known), records cut short, repairs, and how far the records reached.
struct ParameterWalk {
  struct Pending {
    int group_id;
    std::string name;
    Parameter parameter;
  };
  struct CutShort {
    int group_id;
    std::string name;
    std::size_t pos;
  };
  std::vector<Pending> pending;
  std::vector<CutShort> cut_short;
  std::map<int, std::string> group_names;
  std::size_t repaired = 0;
  std::string first_repair;
  std::size_t furthest = 0;
};

// Walks the records in bytes [begin, limit) of `file` into `walk`. A record whose next-record
// offset is impossible (zero-or-backwards, or past the limit) ends the walk when it was the
// last one anyway, else the walk goes on from the record's own end.
void walk_records(const unsigned char* file, std::size_t begin, std::size_t limit,
                  Processor processor, ParameterWalk& walk, std::vector<std::string>& warnings,
                  const std::string& where) {
  std::size_t pos = begin;
  walk.furthest = begin;
  int records = 0;
  while (pos + 2 <= limit && records < 100000) {
    ++records;
    const int name_length = std::abs(static_cast<signed char>(file[pos]));
    const int id = static_cast<signed char>(file[pos + 1]);
    if (name_length == 0 || id == 0) break;  // the end of the section
    const std::size_t name_at = pos + 2;
    const std::size_t offset_at = name_at + static_cast<std::size_t>(name_length);
    if (offset_at + 2 > limit ||
        !plausible_name(file + name_at, static_cast<std::size_t>(name_length))) {
      warnings.push_back(where + "parameter section: unreadable record at byte " +
                         std::to_string(pos) + "; parameters from there on are ignored");
      break;
    }
    const std::string name = to_upper(std::string_view(
        reinterpret_cast<const char*>(file + name_at), static_cast<std::size_t>(name_length)));
    const int offset = load_i16(file + offset_at, processor);
    const std::size_t body = offset_at + 2;
    // The record's end as its offset says (0: the last record).
    const bool last = (offset == 0);
    const long long stated_next = static_cast<long long>(offset_at) + offset;
    const bool offset_valid = !last && stated_next > static_cast<long long>(body) &&
                              stated_next <= static_cast<long long>(limit);
    const std::size_t record_end = offset_valid ? static_cast<std::size_t>(stated_next) : limit;
    std::size_t natural_end = 0;  // where the record's own contents end
    if (id < 0) {
      natural_end = group_body_end(file, body, record_end);
      walk.group_names[-id] = name;
    } else {
      Parameter parameter;
      bool complete = true;
      natural_end = read_parameter_body(file, body, record_end, parameter, complete);
      if (complete) {
        walk.pending.push_back({id, name, std::move(parameter)});
      } else {
        walk.cut_short.push_back({id, name, pos});
      }
    }
    walk.furthest = std::max(walk.furthest, natural_end);
    if (last) break;
    if (offset_valid) {
      pos = static_cast<std::size_t>(stated_next);
      continue;
    }
    // An impossible offset: go on from the record's own end, where the next record (or the
    // section's end, a zero byte) must be.
    ++walk.repaired;
    if (walk.first_repair.empty())
      walk.first_repair = name + " at byte " + std::to_string(pos) + " (offset " +
                          std::to_string(offset) + ") " +
                          (stated_next <= static_cast<long long>(body)
                               ? std::string("points backwards")
                               : "points past the section's end at byte " + std::to_string(limit));
    pos = std::max(natural_end, body);
  }
}

// Files the walk's parameters under their groups; warnings for what was repaired, what ran past
// the section and what was ignored.
void file_parameters(ParameterWalk& walk, std::size_t begin, std::size_t declared_end,
                     Parameters& out, std::vector<std::string>& warnings,
                     const std::string& where) {
  if (walk.repaired > 0)
    warnings.push_back(where + "parameter section: " + std::to_string(walk.repaired) +
                       " record(s) with an impossible next-record offset, first " +
                       walk.first_repair + "; read on from each record's own end");
  if (walk.furthest > declared_end)
    warnings.push_back(
        where + "parameters run past the " + std::to_string((declared_end - (begin - 4)) / kBlock) +
        " parameter block(s) the section declares (to byte " + std::to_string(walk.furthest) + ")");
  for (const ParameterWalk::CutShort& c : walk.cut_short) {
    const auto group = walk.group_names.find(c.group_id);
    const std::string full =
        group == walk.group_names.end()
            ? c.name + " (of undeclared group id " + std::to_string(c.group_id) + ")"
            : group->second + ":" + c.name;
    warnings.push_back(where + "parameter " + full + " at byte " + std::to_string(c.pos) +
                       " runs past the end of the parameter section; ignored");
  }
  std::map<int, std::size_t> orphans;
  for (ParameterWalk::Pending& p : walk.pending) {
    const auto group = walk.group_names.find(p.group_id);
    if (group == walk.group_names.end()) {
      ++orphans[p.group_id];
      continue;
    }
    out.add(group->second, p.name, std::move(p.parameter));
  }
  for (const auto& [id, name] : walk.group_names) out.add_group(name);
  for (const auto& [id, count] : orphans)
    warnings.push_back(where + std::to_string(count) + " parameter(s) of undeclared group id " +
                       std::to_string(id) + " ignored");
}

// Reads the parameter section in bytes [begin, limit) of `file` into `out`, with warnings for
// what was repaired.
void walk_parameters(const unsigned char* file, std::size_t begin, std::size_t limit,
                     std::size_t declared_end, Parameters& out, std::vector<std::string>& warnings,
                     const std::string& where) {
  ParameterWalk walk;
  walk_records(file, begin, limit, out.processor, walk, warnings, where);
  file_parameters(walk, begin, declared_end, out, warnings, where);
}

// ---------------------------------------------------------------------------------------------
// The layout of the data section.

struct Layout {
  Processor processor = Processor::intel;
  bool float_storage = false;
  double scale = 1.0;            // |POINT:SCALE| for int16 coordinates
  std::size_t points = 0;        // per frame, in the data
  std::size_t analog_words = 0;  // per frame, after the points
  std::size_t data_offset = 0;
  std::size_t frame_bytes = 0;
  std::size_t frames = 0;  // whole frames to read
  long first_frame = 1;
  double rate = 0.0;
  std::vector<std::string> labels;        // per point in the data, final names
  std::vector<std::string> descriptions;  // per point in the data
  std::vector<std::size_t> keep;          // points kept, in order
};

class MetaReader {
 public:
  MetaReader(const unsigned char* prefix, std::size_t prefix_size, std::size_t file_size,
             std::string_view file_name, const C3dReadOptions& options, Take& take,
             TakeError& error, C3dInfo& info)
      : file_(prefix),
        size_(prefix_size),
        file_size_(file_size),
        name_(file_name),
        options_(options),
        take_(take),
        error_(error),
        info_(info) {}

  // Reads the header and the parameters from the prefix. False with error set.
  bool read(Layout& layout) {
    if (!read_header(layout)) return false;
    read_parameter_section();
    if (!read_points(layout) || !read_storage(layout) || !read_data_start(layout)) return false;
    const std::size_t declared = read_frame_range(layout);
    read_analog_words(layout, declared);
    if (!count_frames(layout, declared) || !read_rate(layout)) return false;
    read_units();
    if (!read_labels(layout)) return false;
    read_system();
    return select_points(layout);
  }

 private:
  // The header's words (1-based word n at byte 2(n-1)), in the processor's encoding, and where
  // the parameter section is.
  struct Header {
    std::size_t parameter_block = 0;
    std::size_t parameter_offset = 0;
    std::size_t points = 0;
    std::size_t analog = 0;
    long first = 0;
    long last = 0;
    double scale = 0.0;
    std::size_t data_block = 0;
    std::size_t samples_per_frame = 0;
    double rate = 0.0;
  };

  // The key, the parameter section's place and processor byte, and the header's words.
  bool read_header(Layout& layout) {
    if (file_size_ == 0) return fail("empty file (0 bytes)");
    if (file_size_ < kBlock)
      return fail("too short for a C3D file (" + std::to_string(file_size_) +
                  " bytes; the header alone is 512)");
    if (file_[1] != 0x50)
      return fail("not a C3D file: byte 2 is " + hex_byte(file_[1]) + ", not the C3D key 0x50");
    const std::size_t parameter_block = file_[0];
    if (parameter_block < 2)
      return fail("the header's parameter-section pointer (byte 1) is " +
                  std::to_string(parameter_block) +
                  "; it must name a block after the header (2 or more)");
    const std::size_t parameter_offset = (parameter_block - 1) * kBlock;
    if (parameter_offset + 4 > file_size_ || parameter_offset + 4 > size_)
      return fail("the header's parameter-section pointer (block " +
                  std::to_string(parameter_block) + ", byte " + std::to_string(parameter_offset) +
                  ") is outside the file (" + std::to_string(file_size_) + " bytes)");
    info_.parameter_block = parameter_block;
    header_.parameter_block = parameter_block;
    header_.parameter_offset = parameter_offset;
    const unsigned processor_byte = file_[parameter_offset + 3];
    Processor processor = Processor::intel;
    if (processor_byte == 84) {
      processor = Processor::intel;
    } else if (processor_byte == 85) {
      processor = Processor::dec;
    } else if (processor_byte == 86) {
      processor = Processor::mips;
    } else {
      warn("the parameter section's processor byte is " + std::to_string(processor_byte) +
           " (not 84 Intel, 85 DEC or 86 MIPS); read as Intel");
    }
    layout.processor = processor;
    info_.processor = processor;
    params_.processor = processor;

    header_.points = load_u16(file_ + 2, processor);
    header_.analog = load_u16(file_ + 4, processor);
    header_.first = load_u16(file_ + 6, processor);
    header_.last = load_u16(file_ + 8, processor);
    header_.scale = load_f32(file_ + 12, processor);
    header_.data_block = load_u16(file_ + 16, processor);
    header_.samples_per_frame = load_u16(file_ + 18, processor);
    header_.rate = load_f32(file_ + 20, processor);
    return true;
  }

  // The parameters: bounded by the data start when it lies after them (sections overrun their
  // declared block count), else by the declared blocks, else by the file.
  void read_parameter_section() {
    const std::size_t parameter_offset = header_.parameter_offset;
    const std::size_t declared_blocks = file_[parameter_offset + 2];
    const std::size_t declared_end =
        parameter_offset + std::max<std::size_t>(declared_blocks, 1) * kBlock;
    std::size_t limit = std::min(file_size_, size_);
    const std::size_t header_data_offset =
        header_.data_block > 0 ? (header_.data_block - 1) * kBlock : 0;
    if (header_data_offset > parameter_offset) limit = std::min(limit, header_data_offset);
    else limit = std::min(limit, declared_end);
    if (declared_blocks == 0) warn("the parameter section declares 0 blocks");
    walk_parameters(file_, parameter_offset + 4, limit, std::min(declared_end, limit), params_,
                    take_.warnings, prefix());
    if (params_.empty())
      warn(
          "the parameter section holds no groups: points, frames, rate and scale come from the "
          "header, labels are generated");
  }

  // Points per frame.
  bool read_points(Layout& layout) {
    const std::size_t points = header_.points;
    const std::optional<std::size_t> used = params_.count("POINT", "USED");
    if (used && *used != header_.points) {
      warn("POINT:USED is " + std::to_string(*used) + " but the header says " +
           std::to_string(header_.points) + " points per frame; the header's count is used");
    }
    layout.points = points;
    info_.points_per_frame = points;
    if (points != 0) return true;
    std::string what = "no 3D points (the header and POINT:USED say 0)";
    const std::optional<std::size_t> analog_used = params_.count("ANALOG", "USED");
    if ((analog_used && *analog_used > 0) || header_.analog > 0) {
      const std::size_t channels = analog_used ? *analog_used : header_.analog;
      what += ": the file holds only analog data (" + std::to_string(channels) + " channels)";
    } else if (params_.has_group("ROTATION")) {
      what += ": it holds a ROTATION group (segment rotations, not markers)";
    }
    return fail(what);
  }

  // Storage and scale.
  bool read_storage(Layout& layout) {
    const double header_scale = header_.scale;
    const std::optional<double> parameter_scale = params_.scalar("POINT", "SCALE");
    double scale = header_scale;
    if (parameter_scale && std::isfinite(*parameter_scale) && *parameter_scale != 0.0) {
      scale = *parameter_scale;
      // For float storage only the sign matters (the magnitude scales residuals).
      const bool differs = (header_scale < 0) != (*parameter_scale < 0) ||
                           (*parameter_scale > 0 && std::fabs(header_scale - *parameter_scale) >
                                                        1e-6 * std::fabs(*parameter_scale));
      if (std::isfinite(header_scale) && header_scale != 0.0 && differs)
        warn("POINT:SCALE is " + number(*parameter_scale) + " but the header says " +
             number(header_scale) + "; POINT:SCALE is used");
    } else if (!parameter_scale) {
      if (!params_.empty())
        warn("no POINT:SCALE; the header's scale " + number(header_scale) + " is used");
    }
    if (!std::isfinite(scale) || scale == 0.0) {
      return fail("the point scale (POINT:SCALE / header) is " + number(scale) +
                  ": cannot tell int16 from float storage");
    }
    layout.float_storage = scale < 0.0;
    layout.scale = std::fabs(scale);
    info_.float_storage = layout.float_storage;
    info_.point_scale = scale;
    return true;
  }

  // Data start.
  bool read_data_start(Layout& layout) {
    const std::size_t parameter_block = header_.parameter_block;
    const std::size_t header_data_block = header_.data_block;
    const std::optional<std::size_t> parameter_data_start = params_.count("POINT", "DATA_START");
    std::size_t data_block = header_data_block;
    if (data_block <= parameter_block) {
      if (parameter_data_start && *parameter_data_start > parameter_block &&
          *parameter_data_start < 65536) {
        data_block = *parameter_data_start;
        warn("the header's data start (block " + std::to_string(header_data_block) +
             ") is not after the parameters; POINT:DATA_START (block " +
             std::to_string(data_block) + ") is used");
      } else {
        return fail("the data start (header word 9: block " + std::to_string(header_data_block) +
                    ") does not lie after the parameter section (block " +
                    std::to_string(parameter_block) + ")");
      }
    } else if (parameter_data_start && *parameter_data_start != data_block) {
      warn("POINT:DATA_START is " + std::to_string(*parameter_data_start) +
           " but the header says block " + std::to_string(data_block) + "; the header's is used");
    }
    layout.data_offset = (data_block - 1) * kBlock;
    info_.data_block = data_block;
    if (layout.data_offset >= file_size_)
      return fail("the data section (block " + std::to_string(data_block) + ", byte " +
                  std::to_string(layout.data_offset) + ") starts past the end of the file (" +
                  std::to_string(file_size_) + " bytes)");
    return true;
  }

  // Frames: TRIAL's 32-bit fields, else POINT:FRAMES unsigned, else the header. Returns the
  // declared frame count.
  std::size_t read_frame_range(Layout& layout) {
    const long header_first = header_.first;
    const long header_last = header_.last;
    long first = header_first;
    std::size_t declared =
        header_last >= header_first ? std::size_t(header_last - header_first + 1) : 0;
    const std::optional<std::size_t> point_frames = params_.count("POINT", "FRAMES");
    const std::optional<std::size_t> start_lo = params_.count("TRIAL", "ACTUAL_START_FIELD", 0);
    const std::optional<std::size_t> start_hi = params_.count("TRIAL", "ACTUAL_START_FIELD", 1);
    const std::optional<std::size_t> end_lo = params_.count("TRIAL", "ACTUAL_END_FIELD", 0);
    const std::optional<std::size_t> end_hi = params_.count("TRIAL", "ACTUAL_END_FIELD", 1);
    bool from_trial = false;
    if (start_lo && end_lo) {
      // Two unsigned 16-bit words each: low, high (a float writer's values are truncated).
      const long long start = static_cast<long long>(*start_lo & 0xFFFF) +
                              (start_hi ? static_cast<long long>(*start_hi & 0xFFFF) * 65536 : 0);
      const long long end = static_cast<long long>(*end_lo & 0xFFFF) +
                            (end_hi ? static_cast<long long>(*end_hi & 0xFFFF) * 65536 : 0);
      if (end >= start && start >= 0) {
        const std::size_t trial = static_cast<std::size_t>(end - start + 1);
        if (trial != declared) {
          if (trial > 65535 || header_last < header_first || header_last == 65535) {
            from_trial = true;
          } else {
            warn("TRIAL:ACTUAL_START_FIELD..END_FIELD give " + std::to_string(trial) +
                 " frames but the header says " + std::to_string(declared) +
                 "; the header's count is used");
          }
        }
        if (from_trial) {
          declared = trial;
          first = static_cast<long>(start);
        }
      }
    }
    if (!from_trial && point_frames) {
      const std::size_t frames = *point_frames;
      if (frames != declared) {
        if (header_last < header_first || (header_last == 65535 && frames > declared)) {
          declared = frames;
        } else {
          warn("POINT:FRAMES is " + std::to_string(frames) + " but the header's frames " +
               std::to_string(header_first) + ".." + std::to_string(header_last) + " are " +
               std::to_string(declared) + "; the header's count is used");
        }
      }
    }
    if (declared == 0 && header_last < header_first)
      warn("the header's last frame " + std::to_string(header_last) + " is before its first " +
           std::to_string(header_first));
    info_.declared_frames = declared;
    info_.first_frame = first;
    layout.first_frame = first;
    return declared;
  }

  // Analog words per frame: the header's count, unless the file's size says another reading
  // of the ANALOG parameters is what each frame really stores (some writers put the channel
  // count in the header).
  void read_analog_words(Layout& layout, std::size_t declared) {
    const std::size_t header_analog = header_.analog;
    layout.analog_words = header_analog;
    const std::size_t word = layout.float_storage ? 4 : 2;
    const std::size_t data_bytes = file_size_ - layout.data_offset;
    const auto fits = [&](std::size_t analog) {
      const std::size_t needed = declared * (layout.points * 4 + analog) * word;
      return declared > 0 && needed <= data_bytes && data_bytes - needed < kBlock;
    };
    const std::optional<std::size_t> analog_used = params_.count("ANALOG", "USED");
    const std::optional<double> analog_rate = params_.scalar("ANALOG", "RATE");
    const double point_rate = params_.scalar("POINT", "RATE").value_or(header_.rate);
    std::vector<std::pair<std::size_t, std::string>> candidates;
    if (analog_used && analog_rate && std::isfinite(point_rate) && point_rate > 0 &&
        std::isfinite(*analog_rate) && *analog_rate > 0) {
      const double per_frame = double(*analog_used) * (*analog_rate / point_rate);
      if (per_frame >= 0 && per_frame < 1e7 && std::fabs(per_frame - std::round(per_frame)) < 1e-6)
        candidates.push_back({static_cast<std::size_t>(std::lround(per_frame)),
                              "ANALOG:USED x ANALOG:RATE / POINT:RATE"});
    }
    if (analog_used && header_.samples_per_frame > 0 &&
        *analog_used * header_.samples_per_frame < 10000000)
      candidates.push_back({*analog_used * header_.samples_per_frame,
                            "ANALOG:USED x the header's samples per frame"});
    if (!fits(header_analog)) {
      for (const auto& [analog, source] : candidates) {
        if (analog == header_analog || !fits(analog)) continue;
        warn("the header says " + std::to_string(header_analog) +
             " analog samples per frame, but the " + "data section's size fits " +
             std::to_string(analog) + " (" + source + "), which is used");
        layout.analog_words = analog;
        break;
      }
    }
    info_.analog_words_per_frame = layout.analog_words;
  }

  // The frame size and the whole frames the data section holds of those declared.
  bool count_frames(Layout& layout, std::size_t declared) {
    layout.frame_bytes = (layout.points * 4 + layout.analog_words) * (layout.float_storage ? 4 : 2);
    const std::size_t available = (file_size_ - layout.data_offset) / layout.frame_bytes;
    layout.frames = std::min(declared, available);
    if (available < declared) {
      warn("the data section holds " + std::to_string(available) +
           " whole frame(s) but the file declares " + std::to_string(declared) + "; the " +
           std::to_string(available) + " present are read");
    }
    if (layout.frames == 0) {
      if (declared == 0) return fail("the file declares no frames");
      return fail("the data section (byte " + std::to_string(layout.data_offset) + ", " +
                  std::to_string(file_size_ - layout.data_offset) +
                  " bytes) holds no whole frame of " + std::to_string(layout.frame_bytes) +
                  " bytes");
    }
    return true;
  }

  // Rate.
  bool read_rate(Layout& layout) {
    const double header_rate = header_.rate;
    const std::optional<double> parameter_rate = params_.scalar("POINT", "RATE");
    double rate = header_rate;
    if (parameter_rate && std::isfinite(*parameter_rate) && *parameter_rate > 0.0) {
      if (std::isfinite(header_rate) && header_rate > 0.0 &&
          std::fabs(header_rate - *parameter_rate) > 1e-4 * *parameter_rate)
        warn("POINT:RATE is " + number(*parameter_rate) + " Hz but the header says " +
             number(header_rate) + " Hz; POINT:RATE is used");
      rate = *parameter_rate;
    } else if (!params_.empty()) {
      warn("no POINT:RATE; the header's rate " + number(header_rate) + " Hz is used");
    }
    if (!std::isfinite(rate) || !(rate > 0.0))
      return fail("no usable frame rate (POINT:RATE and the header's rate are " + number(rate) +
                  ")");
    if (rate > kMaxRateHz)
      return fail("the frame rate " + number(rate) +
                  " Hz is above 1000000 Hz, the take readers' limit for a frame rate");
    // Times are (frame number - 1) / rate, within +-kMaxTimeSeconds like every reader's.
    const long last = layout.first_frame + static_cast<long>(layout.frames) - 1;
    const double last_time = static_cast<double>(last - 1) / rate;
    const double first_time = static_cast<double>(layout.first_frame - 1) / rate;
    if (!(std::fabs(last_time) < kMaxTimeSeconds && std::fabs(first_time) < kMaxTimeSeconds))
      return fail("the rate " + number(rate) + " Hz puts frame " + std::to_string(last) + " at " +
                  number(last_time) + " s, beyond +-2^32 s (the take readers' limit for times)");
    layout.rate = rate;
    return true;
  }

  // Units.
  void read_units() {
    const std::vector<std::string> units = params_.strings("POINT", "UNITS");
    take_.units = LengthUnit::millimetres;
    take_.units_text = "mm";
    if (units.empty()) {
      if (!params_.empty()) warn("no POINT:UNITS; read as mm");
      return;
    }
    const std::optional<LengthUnit> unit = parse_unit(units[0]);
    take_.units_text = trim_label(units[0]);
    if (unit) {
      take_.units = *unit;
    } else {
      warn("POINT:UNITS \"" + printable(units[0]) + "\" is not mm, cm or m; read as mm");
    }
  }

  std::string prefix() const { return std::string(name_) + ": "; }

  bool fail(std::string message) {
    error_.message = std::move(message);
    return false;
  }

  void warn(const std::string& message) { take_.warnings.push_back(prefix() + message); }

  // Where a string of numbered_strings sits: "POINT:LABELS2 entry 5 (byte 1234)".
  struct StringPlace {
    std::string parameter;
    std::size_t entry = 0;   // 1-based, within the parameter
    std::size_t offset = 0;  // of the string's first byte in the file
  };

  // POINT:LABELS, LABELS2, ... (and DESCRIPTIONS, DESCRIPTIONS2, ...), one per point; `places`
  // (may be NULL) gets where each one is.
  std::vector<std::string> numbered_strings(std::string_view base, std::size_t wanted,
                                            std::vector<StringPlace>* places = nullptr) const {
    std::vector<std::string> out;
    for (int k = 1; k == 1 || (out.size() < wanted && k < 1000); ++k) {
      const std::string name = std::string(base) + (k == 1 ? std::string() : std::to_string(k));
      const std::vector<std::string> more = params_.strings("POINT", name);
      const Parameter* parameter = params_.find("POINT", name);
      if (k > 1 && more.empty() && !parameter) break;
      for (std::size_t j = 0; places && j < more.size(); ++j) {
        const std::size_t width = parameter->dims.empty() ? 1 : parameter->dims[0];
        places->push_back({"POINT:" + name, j + 1,
                           static_cast<std::size_t>(parameter->data - file_) + j * width});
      }
      out.insert(out.end(), more.begin(), more.end());
    }
    return out;
  }

  // A label padded with NULs and spaces is fine; a NUL with text after it would be cut there.
  bool check_label(const std::string& raw, const StringPlace& place, std::size_t point) {
    const std::size_t nul = raw.find('\0');
    if (nul == std::string::npos ||
        raw.find_first_not_of(std::string(" \0", 2), nul) == std::string::npos)
      return true;
    return fail(place.parameter + " entry " + std::to_string(place.entry) + " (point " +
                std::to_string(point) + ") is \"" + printable(raw) +
                "\": a NUL byte inside a label (byte " + std::to_string(place.offset + nul) + ")");
  }

  bool read_labels(Layout& layout) {
    const std::size_t points = layout.points;
    std::vector<StringPlace> places;
    std::vector<std::string> raw = numbered_strings("LABELS", points, &places);
    std::vector<std::string> descriptions = numbered_strings("DESCRIPTIONS", points);
    layout.labels.assign(points, std::string());
    layout.descriptions.assign(points, std::string());
    std::size_t generated = 0;
    for (std::size_t i = 0; i < points; ++i) {
      if (i < raw.size() && !check_label(raw[i], places[i], i + 1)) return false;
      if (i < raw.size()) layout.labels[i] = trim_label(raw[i]);
      if (i < descriptions.size()) layout.descriptions[i] = trim_label(descriptions[i]);
      if (layout.labels[i].empty()) {
        layout.labels[i] = "Point" + std::to_string(i + 1);
        ++generated;
      }
    }
    if (generated > 0 && !params_.empty()) {
      if (raw.size() < points)
        warn("POINT:LABELS name " + std::to_string(raw.size()) + " of " + std::to_string(points) +
             " points; " + std::to_string(generated) +
             " unnamed or empty labels became \"Point<N>\"");
      else
        warn(std::to_string(generated) +
             " empty label(s) became \"Point<N>\" (N is the point's 1-based index)");
    }
    return true;
  }

  void read_system() {
    const auto text = [this](std::string_view name) {
      const std::vector<std::string> values = params_.strings("MANUFACTURER", name);
      std::string out;
      for (const std::string& v : values) {
        const std::string t = trim_label(v);
        if (t.empty()) continue;
        if (!out.empty()) out += ' ';
        out += t;
      }
      return out;
    };
    std::string company = text("COMPANY");
    std::string software = text("SOFTWARE");
    std::string version = text("VERSION");
    if (version.empty()) {
      const Parameter* p = params_.find("MANUFACTURER", "VERSION");
      if (p && p->type != -1) {
        for (std::size_t i = 0; i < p->count() && i < 8; ++i) {
          const std::optional<double> v = params_.scalar("MANUFACTURER", "VERSION", false, i);
          if (!v) break;
          if (!version.empty()) version += '.';
          version += number(*v);
        }
      }
    }
    std::string system = company;
    if (!software.empty()) system += (system.empty() ? "" : ", ") + software;
    if (!version.empty()) system += (system.empty() ? "" : " ") + version;
    take_.system = printable(system, 200);
  }

  // Subjects, --subject, duplicate labels.
  bool select_points(Layout& layout) {
    Subjects subjects = find_subjects(layout);
    info_.subjects = subjects.names;
    layout.keep.clear();
    if (!options_.subject.empty()) {
      if (!keep_subject(layout, subjects)) return false;
    } else {
      keep_all(layout, subjects);
    }
    make_labels_unique(layout);
    return true;
  }

  // Subject prefixes (with their ':') and names, parallel.
  struct Subjects {
    std::vector<std::string> prefixes;
    std::vector<std::string> names;
  };

  static bool has_prefix(const std::string& label, const std::string& prefix) {
    return label.size() > prefix.size() && label.compare(0, prefix.size(), prefix) == 0;
  }

  // SUBJECTS:LABEL_PREFIXES that some label uses, else the prefixes the labels show. In
  // O(n log n) for n labels and prefixes (a file may hold 65,535 of each).
  Subjects find_subjects(const Layout& layout) const {
    Subjects s;
    const std::vector<std::string> declared_prefixes =
        params_.strings("SUBJECTS", "LABEL_PREFIXES");
    const std::vector<std::string> declared_names = params_.strings("SUBJECTS", "NAMES");
    std::vector<std::string_view> sorted(layout.labels.begin(), layout.labels.end());
    std::sort(sorted.begin(), sorted.end());
    // Some label is longer than `prefix` and starts with it: the labels that start with it
    // follow it in sorted order (the first may be `prefix` itself).
    const auto uses_prefix = [&sorted](const std::string& prefix) {
      auto it = std::lower_bound(sorted.begin(), sorted.end(), std::string_view(prefix));
      if (it != sorted.end() && *it == prefix) ++it;
      return it != sorted.end() && it->substr(0, prefix.size()) == prefix;
    };
    std::unordered_set<std::string> listed;
    for (std::size_t i = 0; i < declared_prefixes.size(); ++i) {
      const std::string prefix = trim_label(declared_prefixes[i]);
      if (prefix.empty() || !uses_prefix(prefix)) continue;
      if (!listed.insert(prefix).second) continue;
      s.prefixes.push_back(prefix);
      std::string name = i < declared_names.size() ? trim_label(declared_names[i]) : std::string();
      if (name.empty()) name = prefix.back() == ':' ? prefix.substr(0, prefix.size() - 1) : prefix;
      s.names.push_back(name);
    }
    if (!s.prefixes.empty()) return s;
    for (const std::string& label : layout.labels) {
      const std::size_t colon = label.find(':');
      if (colon == std::string::npos || colon == 0 || colon + 1 == label.size()) continue;
      const std::string prefix = label.substr(0, colon + 1);
      if (!listed.insert(prefix).second) continue;
      s.prefixes.push_back(prefix);
      s.names.push_back(label.substr(0, colon));
    }
    return s;
  }

  // --subject: that subject's points, their prefix stripped.
  bool keep_subject(Layout& layout, const Subjects& s) {
    const std::vector<std::string>& prefixes = s.prefixes;
    const std::vector<std::string>& names = s.names;
    std::size_t chosen = prefixes.size();
    for (std::size_t i = 0; i < prefixes.size() && chosen == prefixes.size(); ++i)
      if (names[i] == options_.subject || prefixes[i] == options_.subject ||
          prefixes[i] == options_.subject + ":")
        chosen = i;
    for (std::size_t i = 0; i < prefixes.size() && chosen == prefixes.size(); ++i)
      if (to_upper(names[i]) == to_upper(options_.subject)) chosen = i;
    if (chosen == prefixes.size()) {
      std::string list;
      for (std::size_t i = 0; i < names.size() && i < 8; ++i)
        list += (list.empty() ? "" : ", ") + ("\"" + names[i] + "\"");
      if (names.size() > 8) list += ", ... (" + std::to_string(names.size()) + " subjects)";
      return fail("subject \"" + options_.subject + "\" is not in the file; " +
                  (names.empty()
                       ? std::string("it has no subject prefixes (labels such as \"Name:Marker\")")
                       : "its subjects are " + list));
    }
    for (std::size_t p = 0; p < layout.points; ++p) {
      if (!has_prefix(layout.labels[p], prefixes[chosen])) continue;
      layout.labels[p] = layout.labels[p].substr(prefixes[chosen].size());
      layout.keep.push_back(p);
    }
    return true;
  }

  // Every point; a single subject's prefix stripped, several subjects' kept (with a warning).
  void keep_all(Layout& layout, const Subjects& s) {
    for (std::size_t p = 0; p < layout.points; ++p) layout.keep.push_back(p);
    if (s.prefixes.size() == 1) {
      for (std::string& label : layout.labels)
        if (has_prefix(label, s.prefixes[0])) label = label.substr(s.prefixes[0].size());
    } else if (s.prefixes.size() > 1) {
      std::string list;
      for (std::size_t i = 0; i < s.names.size() && i < 8; ++i)
        list += (list.empty() ? "" : ", ") + s.names[i];
      if (s.names.size() > 8) list += ", ... (" + std::to_string(s.names.size()) + " subjects)";
      warn("several subjects (" + list +
           "): labels keep their prefixes; --subject NAME keeps one "
           "subject's points with the prefix stripped");
    }
  }

  // Unique names: a repeated label gets "_2", "_3", ... (a name no other kept label has).
  void make_labels_unique(Layout& layout) {
    std::set<std::string> taken;
    std::map<std::string, int> seen;
    std::vector<std::string> renamed;
    for (std::size_t index : layout.keep) taken.insert(layout.labels[index]);
    for (std::size_t index : layout.keep) {
      std::string& label = layout.labels[index];
      const int n = ++seen[label];
      if (n == 1) continue;
      int k = n;
      std::string candidate;
      do {
        candidate = label + "_" + std::to_string(k++);
      } while (taken.count(candidate));
      taken.insert(candidate);
      if (renamed.size() < 8) renamed.push_back("\"" + label + "\" -> \"" + candidate + "\"");
      else if (renamed.size() == 8) renamed.push_back("...");
      label = candidate;
    }
    if (!renamed.empty()) {
      std::string list;
      for (const std::string& r : renamed) list += (list.empty() ? "" : ", ") + r;
      warn("duplicate labels made unique: " + list);
    }
  }

  const unsigned char* file_;
  std::size_t size_;
  std::size_t file_size_;
  std::string_view name_;
  const C3dReadOptions& options_;
  Take& take_;
  TakeError& error_;
  C3dInfo& info_;
  Parameters params_;
  Header header_;
};

// ---------------------------------------------------------------------------------------------
// Frames.

// Decodes `count` frames starting at take frame `first` from `bytes`; counts origin samples.
template <Processor P, bool Float>
std::size_t decode_frames(const Layout& layout, const unsigned char* bytes, std::size_t first,
                          std::size_t count, double* positions, bool origin_is_missing) {
  const std::size_t kept = layout.keep.size();
  const bool all = kept == layout.points;
  std::size_t origin = 0;
  const double scale = layout.scale;
  for (std::size_t f = 0; f < count; ++f) {
    const unsigned char* frame = bytes + f * layout.frame_bytes;
    double* out = positions + (first + f) * kept * 3;
    for (std::size_t k = 0; k < kept; ++k) {
      const std::size_t point = all ? k : layout.keep[k];
      double x, y, z;
      bool missing;
      if constexpr (Float) {
        const unsigned char* p = frame + point * 16;
        const float fx = load_f32(p, P), fy = load_f32(p + 4, P), fz = load_f32(p + 8, P);
        const float residual = load_f32(p + 12, P);
        missing = !(residual >= 0.0f);  // negative or NaN
        x = fx;
        y = fy;
        z = fz;
      } else {
        const unsigned char* p = frame + point * 8;
        const std::int16_t ix = load_i16(p, P), iy = load_i16(p + 2, P), iz = load_i16(p + 4, P);
        const std::int16_t residual = load_i16(p + 6, P);
        missing = residual < 0;
        x = ix * scale;
        y = iy * scale;
        z = iz * scale;
      }
      if (!missing && x == 0.0 && y == 0.0 && z == 0.0) {
        ++origin;
        missing = origin_is_missing;
      }
      // NaN, infinite, or (int16 x a huge POINT:SCALE) beyond a float's range: missing.
      const auto unusable = [](double v) { return !(std::fabs(v) <= kFloatMax); };
      if (missing || unusable(x) || unusable(y) || unusable(z)) {
        out[3 * k] = out[3 * k + 1] = out[3 * k + 2] = kNaN;
      } else {
        out[3 * k] = x;
        out[3 * k + 1] = y;
        out[3 * k + 2] = z;
      }
    }
  }
  return origin;
}

using DecodeFn = std::size_t (*)(const Layout&, const unsigned char*, std::size_t, std::size_t,
                                 double*, bool);

DecodeFn decoder(const Layout& layout) {
  switch (layout.processor) {
    case Processor::intel:
      return layout.float_storage ? decode_frames<Processor::intel, true>
                                  : decode_frames<Processor::intel, false>;
    case Processor::dec:
      return layout.float_storage ? decode_frames<Processor::dec, true>
                                  : decode_frames<Processor::dec, false>;
    case Processor::mips:
      return layout.float_storage ? decode_frames<Processor::mips, true>
                                  : decode_frames<Processor::mips, false>;
  }
  return decode_frames<Processor::intel, true>;
}

// A fresh take that keeps the position buffer's capacity.
void reset_take(Take& take) {
  BigVector<double> positions = std::move(take.positions);
  take = Take{};
  take.positions = std::move(positions);
  take.positions.clear();
  take.format = TakeFormat::c3d;
}

// Fills the take's names, counts, frame numbers and times from the layout, sizes positions.
void shape_take(const Layout& layout, Take& take, bool with_positions = true) {
  const std::size_t kept = layout.keep.size();
  take.marker_names.clear();
  take.marker_descriptions.clear();
  bool any_description = false;
  for (std::size_t index : layout.keep) {
    take.marker_names.push_back(layout.labels[index]);
    take.marker_descriptions.push_back(layout.descriptions[index]);
    any_description = any_description || !layout.descriptions[index].empty();
  }
  if (!any_description) take.marker_descriptions.clear();
  take.data_rate_hz = layout.rate;
  take.camera_rate_hz = layout.rate;
  take.orig_data_rate_hz = layout.rate;
  take.orig_data_start_frame = layout.first_frame;
  take.header_num_frames = static_cast<long>(layout.frames);
  take.header_num_markers = static_cast<long>(kept);
  take.orig_num_frames = static_cast<long>(layout.frames);
  take.frame_numbers.resize(layout.frames);
  take.times.resize(layout.frames);
  for (std::size_t f = 0; f < layout.frames; ++f) {
    const long frame = layout.first_frame + static_cast<long>(f);
    take.frame_numbers[f] = frame;
    take.times[f] = static_cast<double>(frame - 1) / layout.rate;
  }
  if (with_positions) take.positions.resize(layout.frames * kept * 3);
}

void finish(const Layout& layout, std::size_t origin, const C3dReadOptions& options,
            std::string_view file_name, Take& take, C3dInfo& info) {
  info.origin_samples = origin;
  if (origin > 0) {
    take.warnings.push_back(std::string(file_name) + ": " + std::to_string(origin) +
                            " point-frame(s) at exactly (0, 0, 0) with a valid residual " +
                            (options.origin_is_missing
                                 ? "read as missing (the way unseen markers are "
                                   "often written; --keep-origin keeps them)"
                                 : "kept as data (--keep-origin)"));
  }
  (void)layout;
}

}  // namespace

bool looks_like_c3d(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  return size >= 2 && bytes[1] == 0x50 && bytes[0] >= 2;
}

bool parse_c3d(const void* data, std::size_t size, std::string_view file_name, Take& take,
               TakeError& error, const C3dReadOptions& options, C3dInfo* info) {
  error = TakeError{};
  error.file = std::string(file_name);
  C3dInfo local_info;
  C3dInfo& out_info = info ? *info : local_info;
  out_info = C3dInfo{};
  reset_take(take);
  const auto* bytes = static_cast<const unsigned char*>(data);
  Layout layout;
  MetaReader meta(bytes, size, size, file_name, options, take, error, out_info);
  if (!meta.read(layout)) return false;
  shape_take(layout, take);
  const std::size_t origin = decoder(layout)(layout, bytes + layout.data_offset, 0, layout.frames,
                                             take.positions.data(), options.origin_is_missing);
  finish(layout, origin, options, file_name, take, out_info);
  return true;
}

namespace {

// A file opened for unbuffered reading, closed when it goes.
struct OpenFile {
  std::FILE* f = nullptr;
  ~OpenFile() {
    if (f) std::fclose(f);
  }
};

bool read_at(std::FILE* file, std::size_t offset, unsigned char* into, std::size_t bytes) {
  if (std::fseek(file, static_cast<long>(offset), SEEK_SET) != 0) return false;
  return std::fread(into, 1, bytes, file) == bytes;
}

bool read_error(TakeError& error) {
  error.message = std::string("read error: ") + std::strerror(errno);
  return false;
}

// The header block, then everything up to the data start (the parameters), read whole into
// `prefix`.
bool read_prefix(std::FILE* file, std::size_t file_size, std::vector<unsigned char>& prefix,
                 TakeError& error) {
  prefix.resize(std::min(file_size, kBlock));
  if (!prefix.empty() && !read_at(file, 0, prefix.data(), prefix.size())) return read_error(error);
  const std::size_t prefix_size = prefix.size();
  if (prefix_size != kBlock || prefix[1] != 0x50 || prefix[0] < 2) return true;
  const std::size_t parameter_offset = (std::size_t(prefix[0]) - 1) * kBlock;
  if (parameter_offset + 4 > file_size) return true;
  unsigned char section[4];
  if (!read_at(file, parameter_offset, section, 4)) return read_error(error);
  const Processor processor = section[3] == 86   ? Processor::mips
                              : section[3] == 85 ? Processor::dec
                                                 : Processor::intel;
  const std::size_t data_block = load_u16(prefix.data() + 16, processor);
  const std::size_t declared_end = parameter_offset + std::max<std::size_t>(section[2], 1) * kBlock;
  std::size_t wanted = declared_end;
  if (data_block > 0 && (data_block - 1) * kBlock > parameter_offset)
    wanted = (data_block - 1) * kBlock;
  // POINT:DATA_START may be needed when the header's is unusable: then read generously.
  if (data_block == 0 || (data_block - 1) * kBlock <= parameter_offset)
    wanted = std::max(wanted, parameter_offset + 256 * kBlock);
  wanted = std::min(wanted, file_size);
  if (wanted > prefix_size) {
    prefix.resize(wanted);
    if (!read_at(file, prefix_size, prefix.data() + prefix_size, wanted - prefix_size))
      return read_error(error);
  }
  return true;
}

// The data section a chunk of whole frames at a time, straight into the positions (or, with
// `visit`, into a chunk-sized buffer handed over). Adds the origin samples to `origin`.
bool read_data_section(std::FILE* file, const Layout& layout, const C3dReadOptions& options,
                       const C3dFrameVisitor* visit, Take& take, TakeError& error,
                       std::size_t& origin) {
  const std::size_t frames_per_chunk =
      std::max<std::size_t>(1, (std::size_t{1} << 20) / layout.frame_bytes);
  BigVector<unsigned char> chunk;
  chunk.resize(frames_per_chunk * layout.frame_bytes);
  const DecodeFn decode = decoder(layout);
  std::vector<double> scratch(visit ? frames_per_chunk * layout.keep.size() * 3 : 0);
  if (std::fseek(file, static_cast<long>(layout.data_offset), SEEK_SET) != 0) {
    error.message = std::string("cannot seek to the data section: ") + std::strerror(errno);
    return false;
  }
  for (std::size_t f = 0; f < layout.frames; f += frames_per_chunk) {
    const std::size_t count = std::min(frames_per_chunk, layout.frames - f);
    const std::size_t bytes = count * layout.frame_bytes;
    if (std::fread(chunk.data(), 1, bytes, file) != bytes) {
      error.message =
          "read error in the data section at frame " + std::to_string(f + 1) + ": " +
          (std::ferror(file) ? std::strerror(errno) : "the file is shorter than it was");
      return false;
    }
    if (visit) {
      // Decoded into a chunk-sized buffer (frame indices relative to it), then handed over.
      origin += decode(layout, chunk.data(), 0, count, scratch.data(), options.origin_is_missing);
      if (!(*visit)(f, count, scratch.data())) {
        error.message = "reading stopped at frame " + std::to_string(f + 1);
        return false;
      }
    } else {
      origin +=
          decode(layout, chunk.data(), f, count, take.positions.data(), options.origin_is_missing);
    }
  }
  return true;
}

bool read_file(const std::string& path, Take& take, TakeError& error, const C3dReadOptions& options,
               C3dInfo* info, const C3dFrameVisitor* visit) {
  error = TakeError{};
  error.file = path;
  C3dInfo local_info;
  C3dInfo& out_info = info ? *info : local_info;
  out_info = C3dInfo{};
  OpenFile open{std::fopen(path.c_str(), "rb")};
  std::FILE* file = open.f;
  if (!file) {
    error.message = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  std::setvbuf(file, nullptr, _IONBF, 0);
  std::size_t file_size = 0;
  if (std::fseek(file, 0, SEEK_END) == 0) {
    const long end = std::ftell(file);
    if (end >= 0) file_size = static_cast<std::size_t>(end);
  }
  if (std::fseek(file, 0, SEEK_SET) != 0) {
    error.message = std::string("cannot seek: ") + std::strerror(errno);
    return false;
  }
  std::vector<unsigned char> prefix;
  if (!read_prefix(file, file_size, prefix, error)) return false;
  reset_take(take);
  Layout layout;
  MetaReader meta(prefix.data(), prefix.size(), file_size, path, options, take, error, out_info);
  if (!meta.read(layout)) return false;
  std::vector<unsigned char>().swap(prefix);
  shape_take(layout, take, visit == nullptr);
  std::size_t origin = 0;
  if (!read_data_section(file, layout, options, visit, take, error, origin)) return false;
  finish(layout, origin, options, path, take, out_info);
  return true;
}

}  // namespace

bool load_c3d(const std::string& path, Take& take, TakeError& error, const C3dReadOptions& options,
              C3dInfo* info) {
  return read_file(path, take, error, options, info, nullptr);
}

bool scan_c3d(const std::string& path, Take& take, TakeError& error, const C3dFrameVisitor& visit,
              const C3dReadOptions& options, C3dInfo* info) {
  return read_file(path, take, error, options, info, &visit);
}

}  // namespace romface::tools
