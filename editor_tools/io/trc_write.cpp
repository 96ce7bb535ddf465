// TRC writer: the standard 5-line header, a blank line, tab-separated rows; the one writer of
// every TRC the tools write (format_trc, save_trc and the CLI's outputs). Rows are formatted in
// pieces (on a pool when given) and handed to a sink in order, so a long take is never held
// whole as text and the bytes do not depend on the thread count.
#include "trc.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "big_alloc.h"
#include "parallel.h"

namespace romface::tools {

namespace {

void append_double(std::string& out, double value, int decimals) {
  char buffer[64];
  std::to_chars_result r{};
  if (decimals < 0) {
    r = std::to_chars(buffer, buffer + sizeof buffer, value);
  } else {
    r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  }
  if (r.ec != std::errc()) {  // |value| too large for fixed in 64 chars: fall back to shortest
    r = std::to_chars(buffer, buffer + sizeof buffer, value);
  }
  out.append(buffer, static_cast<std::size_t>(r.ptr - buffer));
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

// Appends `value` fixed with `decimals` (< 0: shortest round trip), falling back to the
// shortest form when fixed does not fit before `end`.
char* put_number(char* at, char* end, double value, int decimals) {
  // Fast path, byte-identical to to_chars: scale to an integer and print it, unless the scaled
  // value sits so near a rounding tie that the product's own rounding could decide it.
  static const double kScale[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  if (decimals >= 0 && decimals <= 9 && std::abs(value) < 1e15 / kScale[decimals]) {
    const double scaled = std::abs(value) * kScale[decimals];
    const double whole = std::floor(scaled);
    const double fraction = scaled - whole;
    if (std::abs(fraction - 0.5) > 8 * scaled * 2.220446049250313e-16 + 1e-300) {
      const unsigned long long n =
          static_cast<unsigned long long>(whole) + (fraction > 0.5 ? 1 : 0);
      if (std::signbit(value)) *at++ = '-';
      switch (decimals) {  // constant divisors: multiplications, not divisions
        case 0:
          return put_scaled<0>(at, end, n);
        case 1:
          return put_scaled<1>(at, end, n);
        case 2:
          return put_scaled<2>(at, end, n);
        case 3:
          return put_scaled<3>(at, end, n);
        case 4:
          return put_scaled<4>(at, end, n);
        case 5:
          return put_scaled<5>(at, end, n);
        case 6:
          return put_scaled<6>(at, end, n);
        case 7:
          return put_scaled<7>(at, end, n);
        case 8:
          return put_scaled<8>(at, end, n);
        default:
          return put_scaled<9>(at, end, n);
      }
    }
  }
  std::to_chars_result r = decimals < 0
                               ? std::to_chars(at, end, value)
                               : std::to_chars(at, end, value, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) r = std::to_chars(at, end, value);
  return r.ptr;
}

// The header: 5 lines and a blank one.
std::string trc_header(const Take& take) {
  const std::size_t frames = take.frame_count();
  const std::size_t markers = take.marker_count();
  std::string out;
  out += "PathFileType\t4\t(X/Y/Z)\t";
  out += take.source_name;
  out +=
      "\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
      "\tOrigNumFrames\n";
  append_double(out, take.data_rate_hz, -1);
  out += '\t';
  append_double(out, take.camera_rate_hz > 0.0 ? take.camera_rate_hz : take.data_rate_hz, -1);
  out += '\t';
  out += std::to_string(frames);
  out += '\t';
  out += std::to_string(markers);
  out += '\t';
  out += unit_name(take.units);
  out += '\t';
  append_double(out, take.orig_data_rate_hz > 0.0 ? take.orig_data_rate_hz : take.data_rate_hz, -1);
  out += '\t';
  out += std::to_string(take.orig_data_start_frame);
  out += '\t';
  out +=
      std::to_string(take.orig_num_frames > 0 ? take.orig_num_frames : static_cast<long>(frames));
  out += "\nFrame#\tTime";
  for (const std::string& name : take.marker_names) {
    out += '\t';
    out += name;
    out += "\t\t";
  }
  out += "\n\t";
  for (std::size_t m = 1; m <= markers; ++m) {
    const std::string index = std::to_string(m);
    out += "\tX" + index + "\tY" + index + "\tZ" + index;
  }
  out += "\n\n";
  return out;
}

// Row `f` into [at, end) (end - at >= row_bytes(take)); returns the end of what was written.
char* format_row(const Take& take, std::size_t f, const TrcWriteOptions& options, char* at,
                 char* end) {
  const std::size_t columns = take.marker_count() * 3;
  at = std::to_chars(at, end, take.frame_numbers[f]).ptr;
  *at++ = '\t';
  std::to_chars_result t = std::to_chars(at, end, take.times[f], std::chars_format::fixed);
  if (t.ec != std::errc()) t = std::to_chars(at, end, take.times[f]);
  at = t.ptr;
  const double* row = take.positions.data() + f * columns;
  for (std::size_t c = 0; c < columns; ++c) {
    *at++ = '\t';
    if (!std::isnan(row[c])) {
      at = put_number(at, end, row[c], options.decimals);
    } else if (options.missing_as_nan) {
      *at++ = 'N';
      *at++ = 'a';
      *at++ = 'N';
    }
  }
  *at++ = '\n';
  return at;
}

}  // namespace

bool write_trc(const Take& take, const TrcWriteOptions& options, const ByteSink& sink,
               Parallel* parallel) {
  const std::string header = trc_header(take);
  if (!sink(header.data(), header.size())) return false;
  // A row needs at most 24 + 24 + columns * 342 bytes (a fixed double can be ~330 digits).
  const std::size_t row_bytes = 64 + take.marker_count() * 3 * 342;
  // Rows are formatted in pieces of kRows (one buffer per piece, grown as needed, reused), on
  // the pool when there is one, and written in order: the bytes do not depend on the thread
  // count. Fresh memory is what costs (page faults, zeroing): size the buffers once, from the
  // first row's length, instead of growing them by doubling.
  constexpr std::size_t kRows = 256;
  struct Piece {
    BigVector<char> text;
    std::size_t size = 0;
  };
  std::vector<Piece> pieces(parallel ? parallel->threads() : 1);
  const std::size_t frames = take.frame_count();
  if (frames > 0) {
    std::vector<char> probe(row_bytes);
    const std::size_t typical = static_cast<std::size_t>(
        format_row(take, 0, options, probe.data(), probe.data() + probe.size()) - probe.data());
    for (Piece& piece : pieces) piece.text.resize(kRows * (typical + typical / 4) + row_bytes);
  }
  for (std::size_t first = 0; first < frames; first += kRows * pieces.size()) {
    const std::size_t count = std::min(pieces.size(), (frames - first + kRows - 1) / kRows);
    for_each_chunk(parallel, count, 1, [&](std::size_t begin, std::size_t end, unsigned) {
      for (std::size_t k = begin; k < end; ++k) {
        Piece& piece = pieces[k];
        piece.size = 0;
        const std::size_t from = first + k * kRows, to = std::min(frames, from + kRows);
        for (std::size_t f = from; f < to; ++f) {
          if (piece.text.size() < piece.size + row_bytes)
            piece.text.resize(std::max(piece.size + row_bytes, piece.text.size() * 2));
          char* const at = piece.text.data() + piece.size;
          piece.size += static_cast<std::size_t>(
              format_row(take, f, options, at, piece.text.data() + piece.text.size()) - at);
        }
      }
    });
    for (std::size_t k = 0; k < count; ++k)
      if (!sink(pieces[k].text.data(), pieces[k].size)) return false;
  }
  return true;
}

std::string format_trc(const Take& take, const TrcWriteOptions& options) {
  std::string out;
  write_trc(take, options, [&out](const void* bytes, std::size_t size) {
    out.append(static_cast<const char*>(bytes), size);
    return true;
  });
  return out;
}

bool save_trc(const std::string& path, const Take& take, TakeError& error,
              const TrcWriteOptions& options) {
  return write_file_atomically(
      path,
      [&take, &options](const ByteSink& sink, std::string&) {
        return write_trc(take, options, sink);
      },
      error);
}

}  // namespace romface::tools
