// Writes fuzz_stream seeds: single packets (NAMES with and without units and rate, FRAME with
// occluded markers and the cleaned flag) and sequences of length-prefixed datagrams (byte 0 odd:
// the receiver has a marker order) with a session change, duplicates, reordering, a truncated
// and a corrupted packet. Usage: stream_seeds <out-dir>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "stream_packet.h"

namespace stream = romface::tools::stream;

namespace {

void write(const std::string& path, const std::vector<uint8_t>& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::fclose(f);
}

// [uint16 length][bytes]; bit 15 of the length asks fuzz_stream to reseal the CRC.
void append_datagram(std::vector<uint8_t>& seq, const std::vector<uint8_t>& d,
                     bool reseal = false) {
  const uint16_t n = uint16_t(d.size() | (reseal ? 0x8000u : 0u));
  seq.push_back(uint8_t(n));
  seq.push_back(uint8_t(n >> 8));
  seq.insert(seq.end(), d.begin(), d.end());
}

std::vector<uint8_t> names_packet(uint32_t session, const std::vector<std::string>& names,
                                  double rate, const char* units) {
  std::vector<uint8_t> out;
  std::string error;
  if (!stream::encode_names(session, names, rate, units, out, &error)) {
    std::fprintf(stderr, "stream_seeds: %s\n", error.c_str());
    std::exit(1);
  }
  return out;
}

std::vector<uint8_t> frame_packet(uint32_t session, uint64_t number, std::size_t markers,
                                  uint32_t flags) {
  std::vector<float> xyz(markers * 3);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = float(i) * 1.5f - 3.0f;
  if (markers > 1) xyz[3] = xyz[4] = xyz[5] = std::nanf("");  // marker 1 occluded
  std::vector<uint8_t> out;
  stream::encode_frame(session, number, double(number) / 60.0, xyz.data(), markers, flags, out);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: stream_seeds <out-dir>\n");
    return 2;
  }
  const std::string out = argv[1];
  const std::vector<std::string> abc = {"A", "B", "C"};
  const std::vector<std::string> other = {"D", "A", "E", "long_marker_name_01"};
  write(out + "/names", names_packet(7, abc, 60.0, "mm"));
  write(out + "/names_bare", names_packet(1, {"x"}, 0.0, ""));
  write(out + "/frame", frame_packet(7, 3, 3, 0));
  write(out + "/frame_cleaned", frame_packet(9, 1u << 20, 1, stream::kFrameCleaned));

  for (uint8_t order = 0; order < 2; ++order) {
    std::vector<uint8_t> seq = {uint8_t(0x10 | order)};
    append_datagram(seq, frame_packet(7, 1, 3, 0));  // before any NAMES
    append_datagram(seq, names_packet(7, abc, 60.0, "mm"));
    append_datagram(seq, frame_packet(7, 2, 3, 0));
    append_datagram(seq, frame_packet(7, 2, 3, 0));  // duplicate
    append_datagram(seq, frame_packet(7, 5, 3, stream::kFrameCleaned));
    append_datagram(seq, frame_packet(7, 4, 3, 0));          // reordered
    append_datagram(seq, names_packet(7, abc, 60.0, "mm"));  // the periodic repeat
    std::vector<uint8_t> cut = frame_packet(7, 6, 3, 0);
    cut.resize(cut.size() / 2);
    append_datagram(seq, cut);
    std::vector<uint8_t> corrupt = frame_packet(7, 7, 3, 0);
    corrupt[20] = 0xFF;  // reserved flag bits, CRC resealed by the fuzzer
    append_datagram(seq, corrupt, true);
    append_datagram(seq, names_packet(8, other, 120.0, "m"));  // a new session
    append_datagram(seq, frame_packet(7, 8, 3, 0));            // the old session
    append_datagram(seq, frame_packet(8, 1, 4, 0));
    write(out + "/sequence" + std::to_string(order), seq);
  }
  std::printf("stream_seeds: 6 seeds in %s\n", out.c_str());
  return 0;
}
