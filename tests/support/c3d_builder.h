// A minimal C3D byte builder for tests and benchmarks, written from the format guide and
// independent of romface's own C3D writer, so the reader is tested against files it did not
// write: Intel or MIPS byte order, int16 or float storage, analog words after the points,
// LABELS/LABELS2... past 255 points, POINT:FRAMES and TRIAL:ACTUAL_START/END_FIELD.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

namespace romface_test {

struct C3dBuilder {
  std::size_t points = 1;
  std::size_t frames = 1;
  float rate = 60.0f;
  bool float_storage = true;
  float scale = 0.1f;               // int16: coordinate = value * scale
  std::size_t analog_words = 0;     // per frame, after the points
  bool big_endian = false;          // MIPS (processor 86) instead of Intel (84)
  std::string units = "mm";
  std::vector<std::string> labels;  // default P1, P2, ...
  long first_frame = 1;
  bool trial_fields = false;        // write TRIAL:ACTUAL_START_FIELD / END_FIELD
  std::size_t header_frames_override = 0;  // != 0: the header's last frame says first + this - 1
  // x, y, z, residual of point p in frame f (residual < 0: missing).
  std::function<void(std::size_t f, std::size_t p, float out[4])> sample =
      [](std::size_t f, std::size_t p, float out[4]) {
        out[0] = float(f) + 0.25f;
        out[1] = float(p) + 0.5f;
        out[2] = -1.0f * float(f + p);
        out[3] = 0.0f;
      };

  std::vector<unsigned char> build() const {
    last_offset_at_ = 0;
    data_start_value_at_ = 0;
    std::vector<unsigned char> params;
    params.insert(params.end(), {0x01, 0x50, 0x00, static_cast<unsigned char>(big_endian ? 86 : 84)});
    group(params, "POINT", -1);
    group(params, "ANALOG", -2);
    group(params, "TRIAL", -3);
    int16_param(params, 1, "USED", {static_cast<std::int16_t>(points)});
    int16_param(params, 1, "FRAMES", {static_cast<std::int16_t>(static_cast<std::uint16_t>(
                                         frames > 65535 ? 65535 : frames))});
    float_param(params, 1, "SCALE", float_storage ? -scale : scale);
    float_param(params, 1, "RATE", rate);
    int16_param(params, 1, "DATA_START", {0});
    char_param(params, 1, "UNITS", {units}, units.size());
    std::vector<std::string> names = labels;
    for (std::size_t i = names.size(); i < points; ++i) names.push_back("P" + std::to_string(i + 1));
    for (std::size_t first = 0, k = 1; first < points; first += 255, ++k) {
      const std::vector<std::string> part(names.begin() + long(first),
                                          names.begin() + long(std::min(points, first + 255)));
      char_param(params, 1, k == 1 ? "LABELS" : "LABELS" + std::to_string(k), part, 8);
    }
    int16_param(params, 2, "USED", {0});
    float_param(params, 2, "RATE", rate);
    if (trial_fields) {
      const std::uint32_t start = static_cast<std::uint32_t>(first_frame);
      const std::uint32_t end = static_cast<std::uint32_t>(first_frame + long(frames) - 1);
      int16_param(params, 3, "ACTUAL_START_FIELD",
                  {static_cast<std::int16_t>(start & 0xFFFF), static_cast<std::int16_t>(start >> 16)});
      int16_param(params, 3, "ACTUAL_END_FIELD",
                  {static_cast<std::int16_t>(end & 0xFFFF), static_cast<std::int16_t>(end >> 16)});
    }
    // Terminate: the last record's offset is 0.
    set16(params, last_offset_at_, 0);
    params.push_back(0);
    params.push_back(0);
    const std::size_t parameter_blocks = (params.size() + 511) / 512;
    params.resize(parameter_blocks * 512, 0);
    params[2] = static_cast<unsigned char>(parameter_blocks);
    const std::size_t data_block = 2 + parameter_blocks;
    // DATA_START's value: 2 bytes before the record's description-length byte.
    set16(params, data_start_value_at_, static_cast<std::uint16_t>(data_block));

    const std::size_t word = float_storage ? 4 : 2;
    const std::size_t frame_bytes = (points * 4 + analog_words) * word;
    const std::size_t data_at = 512 + params.size();
    const std::size_t total = (data_at + frames * frame_bytes + 511) / 512 * 512;
    std::vector<unsigned char> file(total, 0);
    std::memcpy(file.data() + 512, params.data(), params.size());
    file[0] = 2;
    file[1] = 0x50;
    set16(file, 2, static_cast<std::uint16_t>(points));
    set16(file, 4, static_cast<std::uint16_t>(analog_words));
    set16(file, 6, static_cast<std::uint16_t>(first_frame));
    const std::size_t header_frames = header_frames_override ? header_frames_override : frames;
    const long last = first_frame + long(header_frames) - 1;
    set16(file, 8, static_cast<std::uint16_t>(last > 65535 ? 65535 : last));
    setf(file, 12, float_storage ? -scale : scale);
    set16(file, 16, static_cast<std::uint16_t>(data_block));
    set16(file, 18, 0);
    setf(file, 20, rate);
    float s[4];
    for (std::size_t f = 0; f < frames; ++f) {
      std::size_t at = data_at + f * frame_bytes;
      for (std::size_t p = 0; p < points; ++p) {
        sample(f, p, s);
        for (int c = 0; c < 4; ++c) {
          if (float_storage) {
            setf(file, at, s[c]);
            at += 4;
          } else {
            const float v = c == 3 ? s[3] : s[c] / scale;
            set16(file, at, static_cast<std::uint16_t>(static_cast<std::int16_t>(v < 0 ? v - 0.5f : v + 0.5f)));
            at += 2;
          }
        }
      }
      for (std::size_t a = 0; a < analog_words; ++a) {
        if (float_storage) setf(file, at, 1234.5f); else set16(file, at, 0x7777);
        at += word;
      }
    }
    return file;
  }

 private:
  void set16(std::vector<unsigned char>& b, std::size_t at, std::uint16_t v) const {
    if (big_endian) {
      b[at] = static_cast<unsigned char>(v >> 8);
      b[at + 1] = static_cast<unsigned char>(v & 0xFF);
    } else {
      b[at] = static_cast<unsigned char>(v & 0xFF);
      b[at + 1] = static_cast<unsigned char>(v >> 8);
    }
  }
  void setf(std::vector<unsigned char>& b, std::size_t at, float f) const {
    std::uint32_t v;
    std::memcpy(&v, &f, 4);
    if (big_endian) {
      for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = static_cast<unsigned char>(v >> (24 - 8 * i));
    } else {
      for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = static_cast<unsigned char>(v >> (8 * i));
    }
  }
  void push16(std::vector<unsigned char>& b, std::uint16_t v) const {
    b.push_back(0);
    b.push_back(0);
    set16(b, b.size() - 2, v);
  }
  // Name, id, then the offset word (patched when the next record starts).
  void begin_record(std::vector<unsigned char>& b, const std::string& name, int id) const {
    if (last_offset_at_ != 0) set16(b, last_offset_at_, static_cast<std::uint16_t>(b.size() - last_offset_at_));
    b.push_back(static_cast<unsigned char>(name.size()));
    b.push_back(static_cast<unsigned char>(static_cast<signed char>(id)));
    b.insert(b.end(), name.begin(), name.end());
    last_offset_at_ = b.size();
    push16(b, 0);
  }
  void group(std::vector<unsigned char>& b, const std::string& name, int id) const {
    begin_record(b, name, id);
    b.push_back(0);  // no description
  }
  void int16_param(std::vector<unsigned char>& b, int group, const std::string& name,
                   const std::vector<std::int16_t>& values) const {
    begin_record(b, name, group);
    b.push_back(2);
    if (values.size() == 1) {
      b.push_back(0);
    } else {
      b.push_back(1);
      b.push_back(static_cast<unsigned char>(values.size()));
    }
    if (name == "DATA_START" && group == 1) data_start_value_at_ = b.size();
    for (std::int16_t v : values) push16(b, static_cast<std::uint16_t>(v));
    b.push_back(0);
  }
  void float_param(std::vector<unsigned char>& b, int group, const std::string& name, float value) const {
    begin_record(b, name, group);
    b.push_back(4);
    b.push_back(0);
    b.resize(b.size() + 4);
    setf(b, b.size() - 4, value);
    b.push_back(0);
  }
  void char_param(std::vector<unsigned char>& b, int group, const std::string& name,
                  const std::vector<std::string>& values, std::size_t width) const {
    begin_record(b, name, group);
    b.push_back(static_cast<unsigned char>(-1 & 0xFF));
    b.push_back(2);
    b.push_back(static_cast<unsigned char>(width));
    b.push_back(static_cast<unsigned char>(values.size()));
    for (const std::string& v : values) {
      std::string padded = v.substr(0, width);
      padded.resize(width, ' ');
      b.insert(b.end(), padded.begin(), padded.end());
    }
    b.push_back(0);
  }

  mutable std::size_t last_offset_at_ = 0;
  mutable std::size_t data_start_value_at_ = 0;
};

}  // namespace romface_test
