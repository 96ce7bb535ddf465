// The cleaned-take writer shared by `clean -o` and `profile --clean-out`.
#include "trc_output.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "big_alloc.h"
#include "cli_io.h"

namespace romface::cli {
namespace {

// A take's metadata without its frames (so format_trc writes just the header).
tools::Take header_only(const tools::Take& take) {
  tools::Take out;
  out.marker_names = take.marker_names;
  out.data_rate_hz = take.data_rate_hz;
  out.camera_rate_hz = take.camera_rate_hz;
  out.units = take.units;
  out.units_text = take.units_text;
  out.source_name = take.source_name;
  out.orig_data_rate_hz = take.orig_data_rate_hz;
  out.orig_data_start_frame = take.orig_data_start_frame;
  out.orig_num_frames = take.orig_num_frames > 0 ? take.orig_num_frames : long(take.frame_count());
  return out;
}

// n / 10^D "." n % 10^D (D digits, zero padded).
template <int D>
char* put_scaled(char* at, char* end, unsigned long long n) {
  constexpr unsigned long long kUnit = [] {
    unsigned long long u = 1;
    for (int i = 0; i < D; ++i) u *= 10;
    return u;
  }();
  at = std::to_chars(at, end, n / kUnit).ptr;
  if constexpr (D > 0) {
    *at++ = '.';
    unsigned long long rest = n % kUnit;
    for (int d = D - 1; d >= 0; --d) {
      at[d] = static_cast<char>('0' + rest % 10);
      rest /= 10;
    }
    at += D;
  }
  return at;
}

// Appends `value` as format_trc writes it: fixed with `decimals` (< 0: shortest round trip),
// falling back to the shortest form when fixed does not fit.
char* put_number(char* at, char* end, double value, int decimals) {
  // Fast path, byte-identical to to_chars: scale to an integer and print it, unless the scaled
  // value sits so near a rounding tie that the product's own rounding could decide it.
  static const double kScale[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  if (decimals >= 0 && decimals <= 9 && std::abs(value) < 1e15 / kScale[decimals]) {
    const double scaled = std::abs(value) * kScale[decimals];
    const double whole = std::floor(scaled);
    const double fraction = scaled - whole;
    if (std::abs(fraction - 0.5) > 8 * scaled * 2.220446049250313e-16 + 1e-300) {
      const unsigned long long n = static_cast<unsigned long long>(whole) + (fraction > 0.5 ? 1 : 0);
      if (std::signbit(value)) *at++ = '-';
      switch (decimals) {  // constant divisors: multiplications, not divisions
        case 0: return put_scaled<0>(at, end, n);
        case 1: return put_scaled<1>(at, end, n);
        case 2: return put_scaled<2>(at, end, n);
        case 3: return put_scaled<3>(at, end, n);
        case 4: return put_scaled<4>(at, end, n);
        case 5: return put_scaled<5>(at, end, n);
        case 6: return put_scaled<6>(at, end, n);
        case 7: return put_scaled<7>(at, end, n);
        case 8: return put_scaled<8>(at, end, n);
        default: return put_scaled<9>(at, end, n);
      }
    }
  }
  std::to_chars_result r = decimals < 0 ? std::to_chars(at, end, value)
                                        : std::to_chars(at, end, value, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) r = std::to_chars(at, end, value);
  return r.ptr;
}

}  // namespace

void write_trc_atomic(const std::string& path, const tools::Take& take, int decimals,
                      const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  tools::TrcWriteOptions options;
  options.decimals = decimals;
  std::string header = tools::format_trc(header_only(take), options);
  {  // NumFrames (third field of the third line) is the whole take's.
    const std::size_t line3 = header.find('\n', header.find('\n') + 1) + 1;
    const std::size_t field3 = header.find('\t', header.find('\t', line3) + 1) + 1;
    const std::size_t end = header.find('\t', field3);
    header.replace(field3, end - field3, std::to_string(take.frame_count()));
  }
  AtomicFile file(path);
  file.write(header.data(), header.size());
  const std::size_t columns = take.marker_count() * 3;
  // A row needs at most 24 + 24 + columns * 342 bytes (a fixed double can be ~330 digits).
  const std::size_t row_bytes = 64 + columns * 342;
  auto format_row = [&](std::size_t f, char* at, char* end) {
    at = std::to_chars(at, end, take.frame_numbers[f]).ptr;
    *at++ = '\t';
    std::to_chars_result t = std::to_chars(at, end, take.times[f], std::chars_format::fixed);
    if (t.ec != std::errc()) t = std::to_chars(at, end, take.times[f]);
    at = t.ptr;
    const double* row = take.positions.data() + f * columns;
    for (std::size_t c = 0; c < columns; ++c) {
      *at++ = '\t';
      if (!std::isnan(row[c])) at = put_number(at, end, row[c], decimals);
    }
    *at++ = '\n';
    return at;
  };
  // Rows are formatted in pieces of kRows on the worker pool (one buffer per piece, grown as
  // needed, reused), and written in order: the bytes do not depend on the thread count.
  // Fresh memory is what costs (page faults, zeroing): size the buffers once, from the first
  // row's length, instead of growing them by doubling.
  constexpr std::size_t kRows = 256;
  tools::Parallel& pool = worker_pool();
  struct Piece {
    tools::BigVector<char> text;
    std::size_t size = 0;
  };
  std::vector<Piece> pieces(pool.threads());
  const std::size_t frames = take.frame_count();
  if (frames > 0) {
    std::vector<char> probe(row_bytes);
    const std::size_t typical = static_cast<std::size_t>(format_row(0, probe.data(), probe.data() + probe.size()) - probe.data());
    for (Piece& piece : pieces) piece.text.resize(kRows * (typical + typical / 4) + row_bytes);
  }
  for (std::size_t first = 0; first < frames; first += kRows * pieces.size()) {
    const std::size_t count = std::min(pieces.size(), (frames - first + kRows - 1) / kRows);
    pool.for_each(count, 1, [&](std::size_t begin, std::size_t end, unsigned) {
      for (std::size_t k = begin; k < end; ++k) {
        Piece& piece = pieces[k];
        piece.size = 0;
        const std::size_t from = first + k * kRows, to = std::min(frames, from + kRows);
        for (std::size_t f = from; f < to; ++f) {
          if (piece.text.size() < piece.size + row_bytes)
            piece.text.resize(std::max(piece.size + row_bytes, piece.text.size() * 2));
          char* const at = piece.text.data() + piece.size;
          piece.size += static_cast<std::size_t>(format_row(f, at, piece.text.data() + piece.text.size()) - at);
        }
      }
    });
    for (std::size_t k = 0; k < count; ++k) file.write(pieces[k].text.data(), pieces[k].size);
  }
  file.commit();
}

}  // namespace romface::cli
