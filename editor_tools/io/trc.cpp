// TRC reader. The header (5 lines) is parsed with simple, forgiving tokenisers; the data rows,
// which are >99% of the bytes, go through one hand-written pass: no line splitting, no per-field
// allocation, numbers parsed in place (a Clinger fast path for plain decimals, fast_float for the
// rest), each field's terminator checked right where the number ends.
#include "trc.h"

#include "parallel.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <system_error>
#include <unordered_map>
#include <utility>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#define ROMFACE_TRC_MAP_FILES 1
#endif

namespace romface::tools {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
bool is_eol(char c) { return c == '\n' || c == '\r'; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

// Printable excerpt of untrusted text for messages: at most 24 characters, bytes escaped.
std::string excerpt(std::string_view text) {
  std::string out;
  const std::size_t limit = 24;
  for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (text.size() > limit) out += "...";
  return out;
}

// 1-based column of `at` in the line starting at line_begin.
std::size_t column(const char* line_begin, const char* at) {
  return static_cast<std::size_t>(at - line_begin) + 1;
}

std::string_view span(const char* first, const char* last) {
  return std::string_view(first, static_cast<std::size_t>(last - first));
}

struct Token {
  std::string_view text;
  std::size_t column;  // 1-based
};

// Whitespace-separated tokens (runs of tabs and spaces are one separator); in a comma-separated
// file (sep ',') commas separate too, so the padding ",,,," of its header lines is skipped.
std::vector<Token> split_whitespace(std::string_view line, char sep = '\t') {
  std::vector<Token> tokens;
  auto separates = [sep](char c) { return is_space(c) || c == sep; };
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && separates(line[i])) ++i;
    if (i == line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && !separates(line[i])) ++i;
    tokens.push_back({line.substr(start, i - start), start + 1});
  }
  return tokens;
}

// Non-empty sep-separated fields, trimmed of spaces.
std::vector<Token> split_nonempty(std::string_view line, char sep) {
  std::vector<Token> tokens;
  std::size_t i = 0;
  while (i <= line.size()) {
    std::size_t stop = line.find(sep, i);
    if (stop == std::string_view::npos) stop = line.size();
    std::size_t a = i, b = stop;
    while (a < b && is_space(line[a])) ++a;
    while (b > a && is_space(line[b - 1])) --b;
    if (b > a) tokens.push_back({line.substr(a, b - a), a + 1});
    i = stop + 1;
  }
  return tokens;
}

// A double in messages: shortest of %.{precision}g.
std::string number_text(double v, int precision = 6) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", precision, v);
  return buffer;
}

// A double in its shortest round-trip form ("0.5", "4.408", "1e-300").
std::string shortest_text(double v) {
  char buffer[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, v);
    if (std::strtod(buffer, nullptr) == v) break;
  }
  return buffer;
}

// "1 named marker", "33 named markers".
std::string named_markers_text(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " named marker" : " named markers");
}

// The header's integers (NumFrames, ...) are whole numbers within 32 bits, checked before they
// become a long (a header may say 1e300).
constexpr double kMaxHeaderInteger = 2147483647.0;

// Powers of ten exactly representable as doubles (10^0 .. 10^22).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

constexpr std::uint64_t kPow10Int[] = {1,      10,      100,      1000,     10000,
                                       100000, 1000000, 10000000, 100000000};

// The row loop's steps are small functions that must stay inlined into it (the TRC parse is a
// hot path, bench/bench_trc_parse.cpp).
#if defined(__GNUC__) || defined(__clang__)
#define ROMFACE_TRC_INLINE inline __attribute__((always_inline))
#else
#define ROMFACE_TRC_INLINE inline
#endif

ROMFACE_TRC_INLINE std::uint64_t load8(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && \
    __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;  // first character in the low byte
}

// Number of leading ASCII digits (0..8) in 8 characters loaded by load8.
ROMFACE_TRC_INLINE int leading_digits(std::uint64_t word) {
  const std::uint64_t x = word ^ 0x3030303030303030ull;  // digits become 0x00..0x09
  const std::uint64_t non_digit =
      (((x & 0x7F7F7F7F7F7F7F7Full) + 0x7676767676767676ull) | x) & 0x8080808080808080ull;
  if (non_digit == 0) return 8;
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctzll(non_digit) >> 3;
#else
  int n = 0;
  while (!(non_digit & (0x80ull << (8 * n)))) ++n;
  return n;
#endif
}

// Value of the first n (0..8) digits of word (fast_float's 8-digit multiply trick after moving
// the n digits to the top so the unused bytes become leading zeros).
ROMFACE_TRC_INLINE std::uint64_t digits_value(std::uint64_t word, int n) {
  if (n == 0) return 0;
  std::uint64_t v = (word - 0x3030303030303030ull) << (8 * (8 - n));
  v = (v * 10) + (v >> 8);
  v = (((v & 0x000000FF000000FFull) * (100 + (1000000ull << 32))) +
       (((v >> 16) & 0x000000FF000000FFull) * (1 + (10000ull << 32)))) >>
      32;
  return v;
}

// Errors after `empty`. out_of_range: finite but beyond a float's range (takes become floats).
enum class NumberStatus { ok, empty, not_a_number, not_finite, out_of_range };

// SWAR path (needs >= 24 bytes from p; it reads at most 17): [-]d{0,7}[.d{0,7}] read 8 bytes at
// a time, digit runs counted and converted without a branch per character (the run lengths vary
// field to field, so per-character branches mispredict). The mantissa is < 10^14, so the
// division below is exact-over-exact and correctly rounded (Clinger), equal to what fast_float
// returns. False when the field is not of that form (nothing written).
template <char Sep>
ROMFACE_TRC_INLINE bool parse_swar(const char* p, double& value, const char** field_end) {
  const char* q = p;
  const bool negative = (*q == '-');
  q += negative;
  const std::uint64_t int_word = load8(q);
  const int int_digits = leading_digits(int_word);
  if (int_digits >= 8) return false;
  std::uint64_t mantissa = digits_value(int_word, int_digits);
  q += int_digits;
  int frac_digits = 0;
  if (*q == '.') {
    ++q;
    const std::uint64_t frac_word = load8(q);
    frac_digits = leading_digits(frac_word);
    mantissa = mantissa * kPow10Int[frac_digits] + digits_value(frac_word, frac_digits);
    q += frac_digits;
  }
  const char t = *q;
  if (!(frac_digits < 8 && (int_digits + frac_digits) > 0 && (t == Sep || t == '\n' || t == '\r')))
    return false;
  // (< 10^14: as a signed integer the conversion needs no unsigned fix-up; the same value)
  const double v = static_cast<double>(static_cast<std::int64_t>(mantissa)) / kPow10[frac_digits];
  value = negative ? -v : v;
  *field_end = q;
  return true;
}

// Scalar path: [-]digits[.digits] with at most 19 digits -> exact integer / exact power of
// ten, correctly rounded as above. `q` is left where the digits end; false when the field is
// not of that form (no value written).
template <char Sep>
ROMFACE_TRC_INLINE bool parse_plain(const char* p, const char* end, double& value, const char*& q) {
  q = p;
  const bool negative = (*q == '-');
  if (negative || *q == '+') ++q;
  std::uint64_t mantissa = 0;
  const char* digits_begin = q;
  while (q != end && static_cast<unsigned char>(*q - '0') < 10) {
    mantissa = mantissa * 10 + static_cast<unsigned>(*q - '0');
    ++q;
  }
  std::ptrdiff_t int_digits = q - digits_begin;
  std::ptrdiff_t frac_digits = 0;
  if (q != end && *q == '.') {
    ++q;
    const char* frac_begin = q;
    while (q != end && static_cast<unsigned char>(*q - '0') < 10) {
      mantissa = mantissa * 10 + static_cast<unsigned>(*q - '0');
      ++q;
    }
    frac_digits = q - frac_begin;
  }
  const std::ptrdiff_t digits = int_digits + frac_digits;
  const bool terminated = (q == end || *q == Sep || *q == ' ' || is_eol(*q));
  if (!(terminated && digits > 0 && digits <= 19 && mantissa <= (std::uint64_t{1} << 53)))
    return false;
  double v = static_cast<double>(mantissa) / kPow10[frac_digits];
  value = negative ? -v : v;
  return true;
}

// General path: E-notation, long mantissas, NaN in any case, junk. On ok `q` is where the
// number ends.
inline NumberStatus parse_general(const char* p, const char* end, double& value, const char*& q) {
  const char* start = (*p == '+') ? p + 1 : p;  // fast_float rejects a leading '+'
  if (start != p && start != end && (*start == '+' || *start == '-'))
    return NumberStatus::not_a_number;
  double parsed = 0.0;
  const fast_float::from_chars_result r = fast_float::from_chars(start, end, parsed);
  if (r.ec != std::errc()) return NumberStatus::not_a_number;
  q = r.ptr;
  if (std::isinf(parsed)) return NumberStatus::not_finite;
  if (std::fabs(parsed) > static_cast<double>(std::numeric_limits<float>::max()))
    return NumberStatus::out_of_range;
  value = parsed;
  return NumberStatus::ok;
}

// Parse one field starting at p (spaces allowed around the number). On return *field_end points
// at the field's terminator (Sep: tab or comma, CR, LF or end) when the status is ok/empty, or at
// the first offending character otherwise; *number_begin at the first non-space character.
template <char Sep>
inline NumberStatus parse_number_field(const char* p, const char* end, double& value,
                                       const char** number_begin, const char** field_end) {
  while (p != end && *p == ' ') ++p;
  *number_begin = p;
  if (p == end || *p == Sep || is_eol(*p)) {
    *field_end = p;
    value = kNaN;
    return NumberStatus::empty;
  }
  if (end - p >= 24 && parse_swar<Sep>(p, value, field_end)) return NumberStatus::ok;
  const char* q = p;
  if (!parse_plain<Sep>(p, end, value, q)) {
    const NumberStatus general = parse_general(p, end, value, q);
    if (general != NumberStatus::ok) {
      *field_end = p;
      return general;
    }
  }
  while (q != end && *q == ' ') ++q;
  *field_end = q;
  if (q != end && *q != Sep && !is_eol(*q)) return NumberStatus::not_a_number;
  if (std::isnan(value)) {
    value = kNaN;
    return NumberStatus::empty;
  }
  return NumberStatus::ok;
}

// reserve() that keeps the contents. Big buffers are BigVectors (huge pages: a 50 MB take would
// otherwise be 12,000 page faults, which on a VM cost as much as parsing the text).
template <typename V>
void reserve_large(V& v, std::size_t n) {
  if (v.capacity() >= n) return;
  V fresh;
  fresh.reserve(n);
  fresh.insert(fresh.end(), v.begin(), v.end());
  v.swap(fresh);
}

// A file read in chunks into one buffer. The parser consumes whole lines and hands back the
// unconsumed tail, so a big take is never held whole as text (a 64 MB take costs its positions
// plus about one chunk, not 64 MB more). A file of at most `whole_file_bytes` is read whole into
// the first buffer: it is then one window, parsed exactly as a text in memory (no chunk
// boundaries to wait at, no read-ahead sharing the threads).
class ChunkSource {
 public:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;  // within one huge page

  ChunkSource(std::FILE* file, std::size_t whole_file_bytes) : file_(file) {
    std::setvbuf(file, nullptr, _IONBF, 0);  // fread straight into our buffers
    if (std::fseek(file, 0, SEEK_END) == 0) {
      const long size = std::ftell(file);
      if (size >= 0) file_size_ = static_cast<long long>(size);
      if (std::fseek(file, 0, SEEK_SET) != 0) file_size_ = -1;
    }
    // One byte more than the file: the read that fills it meets the end of the file.
    const bool whole =
        file_size_ >= 0 && static_cast<unsigned long long>(file_size_) < whole_file_bytes;
    buffer_.resize(whole ? static_cast<std::size_t>(file_size_) + 1 : kChunk);
  }

  // Moves [keep, data() + size()) to the front, then reads until the buffer is full or the file
  // ends. A buffer that is full of kept bytes (a line longer than it) doubles first. False on a
  // read error.
  bool refill(const char* keep) {
    const std::size_t kept = size_ - static_cast<std::size_t>(keep - buffer_.data());
    offset_ += size_ - kept;
    if (kept > 0 && keep != buffer_.data()) std::memmove(buffer_.data(), keep, kept);
    size_ = kept;
    if (size_ == buffer_.size()) buffer_.resize(buffer_.size() * 2);
    return fill(buffer_, size_, eof_);
  }

  // Fills the second buffer with [keep, data() + size()) followed by the file's next bytes, while
  // the caller may still read the current buffer below `keep` (a worker reads ahead while the
  // window is parsed). swap_prefetched() then makes it current. False on a read error.
  bool prefetch(const char* keep) {
    const std::size_t kept = size_ - static_cast<std::size_t>(keep - buffer_.data());
    back_offset_ = offset_ + (size_ - kept);
    if (back_.size() < std::max(buffer_.size(), 2 * kept))
      back_.resize(std::max(buffer_.size(), 2 * kept));
    if (kept > 0) std::memcpy(back_.data(), keep, kept);
    back_size_ = kept;
    back_eof_ = eof_;
    return fill(back_, back_size_, back_eof_);
  }
  void swap_prefetched() {
    buffer_.swap(back_);
    size_ = back_size_;
    offset_ = back_offset_;
    eof_ = back_eof_;
  }

  const char* data() const { return buffer_.data(); }
  std::size_t size() const { return size_; }
  bool eof() const { return eof_; }
  // File offset of data()[0].
  std::size_t offset() const { return offset_; }
  // Bytes in the file, or -1 when it cannot be told (a pipe).
  long long file_size() const { return file_size_; }

 private:
  // Reads into buffer[size, buffer.size()) until it is full or the file ends.
  bool fill(BigVector<char>& buffer, std::size_t& size, bool& eof) {
    while (size < buffer.size() && !eof) {
      const std::size_t n = std::fread(buffer.data() + size, 1, buffer.size() - size, file_);
      size += n;
      if (n == 0 || size < buffer.size()) {
        if (std::ferror(file_)) return false;
        if (std::feof(file_)) eof = true;
      }
    }
    return true;
  }

  std::FILE* file_;
  BigVector<char> buffer_, back_;
  std::size_t size_ = 0, back_size_ = 0;
  std::size_t offset_ = 0, back_offset_ = 0;
  long long file_size_ = -1;
  bool eof_ = false, back_eof_ = false;
};

class Parser {
 public:
  // Parses `text` whole, or (source != NULL) the file behind it chunk by chunk: `text` is then
  // the source's first buffer, holding at least the 5 header lines (or the whole file).
  Parser(std::string_view text, std::string_view file_name, Take& take, TakeError& error,
         ChunkSource* source, Parallel* parallel, const TrcReadOptions& options)
      : begin_(text.data()),
        end_(text.data() + text.size()),
        source_(source),
        parallel_(parallel),
        options_(options),
        take_(take),
        error_(error) {
    error_ = TakeError{};
    error_.file = std::string(file_name);
  }

  bool run() {
    // Start from a fresh take but keep the big buffers' capacity: re-parsing into the same Take
    // (the CLI's batch mode, the benchmark) then costs no allocation and no page faults.
    BigVector<double> positions = std::move(take_.positions);
    std::vector<long> frames = std::move(take_.frame_numbers);
    std::vector<double> times = std::move(take_.times);
    take_ = Take{};
    take_.positions = std::move(positions);
    take_.frame_numbers = std::move(frames);
    take_.times = std::move(times);
    take_.positions.clear();
    take_.frame_numbers.clear();
    take_.times.clear();
    if (begin_ == end_) return fail(1, 1, "empty file");
    cursor_ = begin_;
    if (end_ - cursor_ >= 3 && std::memcmp(cursor_, "\xEF\xBB\xBF", 3) == 0) cursor_ += 3;
    if (!parse_path_row()) return false;
    if (!parse_key_rows()) return false;
    if (!parse_marker_row()) return false;
    if (!parse_component_row()) return false;
    if (!parse_rows()) return false;
    check_counts();
    report_row_checks();
    const RegularStep regular = regular_step(take_.times);
    check_steps(regular);
    check_rate(regular);
    return true;
  }

 private:
  struct Line {
    std::string_view text;  // without the line ending
    std::size_t number = 0;
    bool terminated = false;
  };

  bool fail(std::size_t line, std::size_t column, std::string message) {
    return set_error(error_, line, column, std::move(message));
  }

  static bool set_error(TakeError& error, std::size_t line, std::size_t column,
                        std::string message) {
    error.line = line;
    error.column = column;
    error.message = std::move(message);
    return false;
  }

  void warn(std::size_t line, const std::string& message) {
    take_.warnings.push_back(error_.file + ":" + std::to_string(line) + ": " + message);
  }

  bool at_end() const { return cursor_ == end_; }

  Line next_line() {
    Line line;
    line.number = ++line_number_;
    const void* nl = std::memchr(cursor_, '\n', static_cast<std::size_t>(end_ - cursor_));
    const char* stop = nl ? static_cast<const char*>(nl) : end_;
    const char* text_end = stop;
    if (text_end != cursor_ && text_end[-1] == '\r') --text_end;
    line.text = std::string_view(cursor_, static_cast<std::size_t>(text_end - cursor_));
    line.terminated = (nl != nullptr);
    cursor_ = nl ? stop + 1 : end_;
    return line;
  }

  bool parse_path_row() {
    const Line line = next_line();
    // "PathFileType," (a spreadsheet's export): the whole file is comma-separated.
    constexpr std::string_view kKey = "PathFileType";
    std::size_t lead = 0;
    while (lead < line.text.size() && is_space(line.text[lead])) ++lead;
    if (line.text.size() - lead > kKey.size() &&
        iequals(line.text.substr(lead, kKey.size()), kKey) && line.text[lead + kKey.size()] == ',')
      sep_ = ',';
    const std::vector<Token> tokens = split_whitespace(line.text, sep_);
    if (tokens.empty() || !iequals(tokens[0].text, "PathFileType")) {
      if (std::optional<std::string> utf16 = utf16_refusal(line.text.data(), line.text.size()))
        return fail(line.number, 1, std::move(*utf16));
      const std::string_view found = tokens.empty() ? line.text : tokens[0].text;
      return fail(line.number, tokens.empty() ? 1 : tokens[0].column,
                  "not a TRC file: expected \"PathFileType\" at the start, found \"" +
                      excerpt(found) + "\"");
    }
    const std::size_t xyz = line.text.find("(X/Y/Z)");
    if (xyz != std::string_view::npos) {
      std::string_view rest = line.text.substr(xyz + 7);
      while (!rest.empty() && (is_space(rest.front()) || rest.front() == sep_))
        rest.remove_prefix(1);
      while (!rest.empty() && (is_space(rest.back()) || rest.back() == sep_)) rest.remove_suffix(1);
      take_.source_name = std::string(rest);
    }
    return true;
  }

  bool parse_header_number(const Token& value, std::size_t line, std::string_view key,
                           double& out) {
    double v = 0.0;
    const char* first = value.text.data();
    const char* last = first + value.text.size();
    if (first != last && *first == '+') ++first;
    const fast_float::from_chars_result r = fast_float::from_chars(first, last, v);
    if (r.ec != std::errc() || r.ptr != last || !std::isfinite(v)) {
      return fail(line, value.column,
                  "header value \"" + excerpt(value.text) + "\" for " + std::string(key) +
                      " is not a number");
    }
    out = v;
    return true;
  }

  // A header integer: a count (0 up) or, with `signed_range`, a frame number; whole and within
  // 32 bits, checked before it becomes a long.
  bool parse_header_integer(const Token& value, std::size_t line, std::string_view key,
                            bool signed_range, long& out) {
    double v = 0.0;
    if (!parse_header_number(value, line, key, v)) return false;
    const double low = signed_range ? -kMaxHeaderInteger - 1.0 : 0.0;
    if (!(v >= low && v <= kMaxHeaderInteger && v == std::floor(v))) {
      return fail(line, value.column,
                  std::string(key) + " " + excerpt(value.text) + " is not " +
                      (signed_range ? "a frame number (a whole number from -2147483648"
                                    : "a count (a whole number from 0") +
                      " to 2147483647)");
    }
    out = static_cast<long>(v);
    return true;
  }

  // Over 80 lines: the two header rows (keys, then values) checked key by key, each check with
  // its own message and column; splitting it would only pass the rows around.
  bool parse_key_rows() {
    if (at_end()) {
      return fail(
          line_number_ + 1, 1,
          "file ends in the header (expected the DataRate CameraRate ... row); is it truncated?");
    }
    const Line keys_line = next_line();
    const std::vector<Token> keys = split_whitespace(keys_line.text, sep_);
    if (keys.empty()) {
      return fail(
          keys_line.number, 1,
          "expected the header key row (DataRate CameraRate NumFrames ...), found an empty line");
    }
    if (at_end()) {
      return fail(keys_line.number + 1, 1,
                  "file ends in the header (expected the row of header values); is it truncated?");
    }
    const Line values_line = next_line();
    const std::vector<Token> values = split_whitespace(values_line.text, sep_);

    bool have_data_rate = false, have_camera_rate = false, have_units = false;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::string_view key = keys[i].text;
      if (i >= values.size()) {
        return fail(values_line.number, values_line.text.size() + 1,
                    "header has " + std::to_string(keys.size()) + " keys but " +
                        std::to_string(values.size()) + " values (no value for " + excerpt(key) +
                        ")");
      }
      const Token& value = values[i];
      double number = 0.0;
      if (iequals(key, "Units")) {
        const std::string_view u = value.text;
        if (iequals(u, "mm")) take_.units = LengthUnit::millimetres;
        else if (iequals(u, "cm")) take_.units = LengthUnit::centimetres;
        else if (iequals(u, "m")) take_.units = LengthUnit::metres;
        else
          return fail(values_line.number, value.column,
                      "units \"" + excerpt(u) + "\" are not supported (expected mm, cm or m)");
        take_.units_text = std::string(u);
        have_units = true;
      } else if (iequals(key, "DataRate")) {
        if (!parse_header_number(value, values_line.number, key, number)) return false;
        if (!(number > 0.0))
          return fail(values_line.number, value.column, "DataRate must be positive");
        if (number > kMaxRateHz)
          return fail(values_line.number, value.column,
                      "DataRate " + excerpt(value.text) +
                          " Hz is above 1000000 Hz, the take readers' limit for a frame rate");
        take_.data_rate_hz = number;
        have_data_rate = true;
      } else if (iequals(key, "CameraRate")) {
        if (!parse_header_number(value, values_line.number, key, number)) return false;
        if (!(number > 0.0))
          return fail(values_line.number, value.column, "CameraRate must be positive");
        if (number > kMaxRateHz)
          return fail(values_line.number, value.column,
                      "CameraRate " + excerpt(value.text) +
                          " Hz is above 1000000 Hz, the take readers' limit for a frame rate");
        take_.camera_rate_hz = number;
        have_camera_rate = true;
      } else if (iequals(key, "NumFrames")) {
        if (!parse_header_integer(value, values_line.number, key, false, take_.header_num_frames))
          return false;
      } else if (iequals(key, "NumMarkers")) {
        if (!parse_header_integer(value, values_line.number, key, false, take_.header_num_markers))
          return false;
      } else if (iequals(key, "OrigDataRate")) {
        if (!parse_header_number(value, values_line.number, key, number)) return false;
        take_.orig_data_rate_hz = number;
      } else if (iequals(key, "OrigDataStartFrame")) {
        if (!parse_header_integer(value, values_line.number, key, true,
                                  take_.orig_data_start_frame))
          return false;
      } else if (iequals(key, "OrigNumFrames")) {
        if (!parse_header_integer(value, values_line.number, key, false, take_.orig_num_frames))
          return false;
      }
    }
    if (!have_data_rate) {
      if (!have_camera_rate || !(take_.camera_rate_hz > 0.0)) {
        return fail(keys_line.number, 1, "header has no DataRate (nor a positive CameraRate)");
      }
      take_.data_rate_hz = take_.camera_rate_hz;
      rate_key_ = "CameraRate";
      warn(keys_line.number, "no DataRate; using CameraRate");
    }
    if (!have_camera_rate) take_.camera_rate_hz = take_.data_rate_hz;
    if (!(take_.orig_data_rate_hz > 0.0 && take_.orig_data_rate_hz <= kMaxRateHz))
      take_.orig_data_rate_hz = take_.data_rate_hz;
    if (!have_units) warn(keys_line.number, "no Units in the header; assuming mm");
    values_line_ = values_line.number;
    return true;
  }

  bool parse_marker_row() {
    if (at_end()) {
      return fail(
          line_number_ + 1, 1,
          "file ends in the header (expected the Frame# Time <markers> row); is it truncated?");
    }
    const Line line = next_line();
    const std::vector<Token> fields = split_nonempty(line.text, sep_);
    if (fields.empty() || !iequals(fields[0].text, "Frame#")) {
      return fail(line.number, fields.empty() ? 1 : fields[0].column,
                  "expected \"Frame#\" to start the marker-name row, found \"" +
                      excerpt(fields.empty() ? line.text : fields[0].text) + "\"");
    }
    if (fields.size() < 2 || !iequals(fields[1].text, "Time")) {
      return fail(line.number, fields.size() < 2 ? line.text.size() + 1 : fields[1].column,
                  "expected \"Time\" after \"Frame#\" in the marker-name row");
    }
    if (fields.size() == 2) {
      return fail(
          line.number, line.text.size() + 1,
          "the file names no markers (nothing after Frame# and Time in the marker-name row; "
          "NumMarkers " +
              std::to_string(take_.header_num_markers) +
              "), so nothing can be matched to a profile");
    }
    return read_marker_names(fields, line.number);
  }

  // The names of the marker-name row (fields[2] on): no NUL byte (a C string would cut it), each
  // once (a hash set: a row of 10^6 names is read in linear time), at most kTrcMaxMarkers.
  bool read_marker_names(const std::vector<Token>& fields, std::size_t line) {
    const std::size_t count = fields.size() - 2;
    const std::size_t most = options_.max_markers;
    if (count > most) {
      const Token& over = fields[2 + most];
      return fail(line, over.column,
                  "the marker-name row names " + std::to_string(count) + " markers, more than " +
                      std::to_string(most) + " (the reader's limit); marker " +
                      std::to_string(most + 1) + " is \"" + excerpt(over.text) + "\"");
    }
    std::unordered_map<std::string_view, std::size_t> seen;
    seen.reserve(count);
    take_.marker_names.reserve(count);
    for (std::size_t i = 2; i < fields.size(); ++i) {
      const std::string_view name = fields[i].text;
      const std::size_t nul = name.find('\0');
      if (nul != std::string_view::npos) {
        return fail(line, fields[i].column + nul,
                    "marker " + std::to_string(i - 1) + "'s name \"" + excerpt(name) +
                        "\" holds a NUL byte");
      }
      const auto inserted = seen.emplace(name, i - 1);
      if (!inserted.second) {
        return fail(line, fields[i].column,
                    "marker \"" + excerpt(name) + "\" is named twice (markers " +
                        std::to_string(inserted.first->second) + " and " + std::to_string(i - 1) +
                        ")");
      }
      take_.marker_names.emplace_back(name);
    }
    marker_line_ = line;
    return true;
  }

  // The X1 Y1 Z1 ... row. Its alignment is not checked (it is misaligned in real files); a file
  // without it (first token numeric) goes straight to the data.
  bool parse_component_row() {
    if (at_end()) {
      return fail(line_number_ + 1, 1,
                  "file ends in the header (expected the X1 Y1 Z1 ... row); is it truncated?");
    }
    const char* save = cursor_;
    const std::size_t save_number = line_number_;
    const Line line = next_line();
    const std::vector<Token> tokens = split_whitespace(line.text, sep_);
    if (!tokens.empty() && tokens[0].text[0] != 'X' && tokens[0].text[0] != 'x') {
      warn(line.number, "no X1 Y1 Z1 row after the marker names");
      cursor_ = save;
      line_number_ = save_number;
    }
    return true;
  }

  // Slow path for a row that does not start with a digit: blank (skip) or an error.
  // Returns 1 to skip the line, 0 on error, 2 to parse it as a row.
  int classify_row_start(const char* line_begin, std::size_t line_number, TakeError& error) const {
    const char* p = line_begin;
    bool saw_separator = false;  // a line of separators only (",,,," in a CSV export) is blank
    while (p != end_ && *p != '\n' && (is_space(*p) || *p == sep_)) {
      if (*p == sep_) saw_separator = true;
      ++p;
    }
    if (p == end_ || *p == '\n') return 1;
    if (saw_separator) {
      set_error(error, line_number, 1, "row has no frame number (first field is empty)");
      return 0;
    }
    return 2;
  }

  bool field_error(NumberStatus status, const char* line_begin, std::size_t line_number,
                   const char* number_begin, std::size_t column_index, TakeError& error) const {
    const char* stop = number_begin;
    while (stop != end_ && *stop != sep_ && !is_eol(*stop)) ++stop;
    const std::string text = excerpt(span(number_begin, stop));
    std::string where;
    const std::size_t markers = take_.marker_names.size();
    if (column_index == 0) {
      where = "time";
    } else if (column_index > markers * 3) {
      where =
          "field " + std::to_string(2 + column_index) + ", past the " + named_markers_text(markers);
    } else {
      const std::size_t c = column_index - 1;
      static const char* const axes[] = {"X", "Y", "Z"};
      where = "marker " + take_.marker_names[c / 3] + ", " + axes[c % 3];
    }
    const char* what = status == NumberStatus::not_finite     ? "is not finite"
                       : status == NumberStatus::out_of_range ? "is beyond a 32-bit float's range"
                                                              : "is not a number";
    return set_error(error, line_number, column(line_begin, number_begin),
                     "field \"" + text + "\" " + what + " (" + where + ")");
  }

  static std::size_t count_newlines(const char* first, const char* last) {
    std::size_t n = 0;
    for (const char* p = first;;) {
      const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(last - p));
      if (!nl) return n;
      ++n;
      p = static_cast<const char*>(nl) + 1;
    }
  }

  // The most rows this take may hold: max_rows, and max_samples marker-frames.
  std::size_t row_limit() const {
    return std::min(options_.max_rows, options_.max_samples / take_.marker_names.size());
  }

  void reserve_rows(std::size_t rows) {
    rows = std::min(rows, row_limit());
    reserve_large(take_.positions, rows * take_.marker_names.size() * 3);
    reserve_large(take_.frame_numbers, rows);
    reserve_large(take_.times, rows);
  }

  // Rows of a file read in chunks, estimated from the first window's bytes per row and the file
  // size (NumFrames, when plausible, is trusted a little further): the position array is then
  // allocated once, at about its final size.
  std::size_t estimate_rows(const char* first, const char* window_end) const {
    const std::size_t newlines = count_newlines(first, window_end);
    const long long size = source_->file_size();
    const std::size_t offset =
        source_->offset() + static_cast<std::size_t>(first - source_->data());
    if (size < 0 || newlines == 0 || static_cast<std::size_t>(size) <= offset) return newlines + 1;
    const double bytes_per_row = double(window_end - first) / double(newlines);
    const double remaining = double(static_cast<std::size_t>(size) - offset);
    std::size_t rows = static_cast<std::size_t>(remaining / bytes_per_row);
    rows += rows / 32 + 16;
    const long header = take_.header_num_frames;
    if (header > 0 && static_cast<std::size_t>(header) >= rows &&
        static_cast<std::size_t>(header) <= 2 * rows)
      rows = static_cast<std::size_t>(header) + 1;
    return rows;
  }

  bool refill_from(const char* keep) {
    if (!source_->refill(keep))
      return fail(0, 0, std::string("read error: ") + std::strerror(errno));
    begin_ = cursor_ = source_->data();
    end_ = source_->data() + source_->size();
    return true;
  }

  bool parse_rows() {
    if (!source_)  // one window: its pieces count their rows, make_room reserves them
      return parse_window(end_, true, false);
    bool reserved = false;
    for (;;) {
      const bool final = source_->eof();
      const char* window_end = end_;
      if (!final) {
        const char* last_nl = end_;
        while (last_nl != cursor_ && last_nl[-1] != '\n') --last_nl;
        if (last_nl == cursor_) {  // not one whole line in the buffer: read more (grows it if full)
          if (!refill_from(cursor_)) return false;
          continue;
        }
        window_end = last_nl;
      }
      if (!reserved && !final)  // (a final window's pieces count its rows: make_room)
        reserve_rows(estimate_rows(cursor_, window_end));
      reserved = true;
      // With a pool, the next chunk is read while this window is parsed.
      const bool read_ahead = !final && parallel_ && parallel_->threads() > 1;
      if (!parse_window(window_end, final, read_ahead)) return false;
      if (final) return true;
      if (read_ahead) {
        if (!read_ahead_ok_) return fail(0, 0, std::string("read error: ") + std::strerror(errno));
        source_->swap_prefetched();
        begin_ = cursor_ = source_->data();
        end_ = source_->data() + source_->size();
      } else if (!refill_from(cursor_)) {
        return false;
      }
    }
  }

  // What the rows' checks found (one kind per member group: how many rows, the first's line and
  // what it held). Pieces gather their own; they are merged in file order.
  struct RowStats {
    std::size_t extra_rows = 0, extra_line = 0, extra_fields = 0;  // data past the named markers
    std::size_t repeat_rows = 0, repeat_line = 0;  // time equal to the previous row's
    double repeat_time = 0.0;
    std::size_t break_rows = 0, break_line = 0;  // Frame# not the previous + 1
    long break_from = 0, break_to = 0;

    void note_repeat(std::size_t line, double time) {
      if (repeat_rows++ == 0) {
        repeat_line = line;
        repeat_time = time;
      }
    }
    void note_break(std::size_t line, long from, long to) {
      if (break_rows++ == 0) {
        break_line = line;
        break_from = from;
        break_to = to;
      }
    }
    // Appends `later` (the stats of rows after these).
    void merge(const RowStats& later) {
      if (later.extra_rows > 0) {
        if (extra_rows == 0) extra_line = later.extra_line;
        extra_rows += later.extra_rows;
        extra_fields = std::max(extra_fields, later.extra_fields);
      }
      if (later.repeat_rows > 0) {
        if (repeat_rows == 0) {
          repeat_line = later.repeat_line;
          repeat_time = later.repeat_time;
        }
        repeat_rows += later.repeat_rows;
      }
      if (later.break_rows > 0) {
        if (break_rows == 0) {
          break_line = later.break_line;
          break_from = later.break_from;
          break_to = later.break_to;
        }
        break_rows += later.break_rows;
      }
    }
  };

  // A parsed row's frame number and time, where it is (time_column: of its Time field; set only
  // for a piece's first row, the one checked against the previous piece).
  struct RowMark {
    double time = 0.0;
    long frame = 0;
    std::size_t line = 0;
    std::size_t time_column = 0;
  };

  // One contiguous piece of a window, parsed on its own (possibly on a worker thread): rows go
  // to slots [first_row, first_row + max_rows) of the take's arrays, errors to `error`.
  struct Piece {
    const char* begin = nullptr;
    const char* end = nullptr;
    std::size_t first_line = 0;  // line number of the line before `begin`
    std::size_t first_row = 0;
    std::size_t newlines = 0;
    std::size_t max_rows = 0;   // newlines in the piece (+1 for an unterminated last line)
    std::size_t rows = 0;       // rows parsed
    std::size_t last_line = 0;  // line number of the piece's last line
    bool ok = true;
    TakeError error;
    RowStats stats;          // of its rows after the first (the first's are found on merging)
    bool has_first = false;  // its first row was parsed whole (it may fail later)
    RowMark first, last;     // its first and last rows
    // (row in the piece, line) at its first row and wherever the lines jump (Take::frame_lines).
    std::vector<std::pair<std::size_t, std::size_t>> lines;
  };

  // Checks a row against the one before it (order of times, Frame# sequence). Returns false
  // with `error` set when the time goes back.
  static bool check_order(const RowMark& previous, double time, long frame, std::size_t line,
                          std::size_t time_column, RowStats& stats, TakeError& error) {
    if (time < previous.time) {
      return set_error(error, line, time_column,
                       "time " + shortest_text(time) + " is less than the previous row's time " +
                           shortest_text(previous.time) + " (line " +
                           std::to_string(previous.line) + "): times must not decrease");
    }
    if (time == previous.time) stats.note_repeat(line, time);
    if (frame <= previous.frame || frame - 1 != previous.frame)
      stats.note_break(line, previous.frame, frame);
    return true;
  }

  // 1-based column of the Time field of a row that parsed (a separator follows Frame#).
  template <char Sep>
  static std::size_t time_column_of(const char* line_begin) {
    const char* p = line_begin;
    while (*p != Sep) ++p;
    ++p;
    while (*p == ' ') ++p;
    return column(line_begin, p);
  }

  // Rows in [cursor_, window_end). The window ends after a newline unless it is the last one
  // (`final`), where an unterminated last row is allowed. A big window is cut at newlines into
  // one piece per thread of the pool; pieces write to disjoint slots (one per newline, an upper
  // bound on their rows), are checked in file order (the first error in the file wins) and
  // closed up when a piece had blank lines. Each piece's first row is checked against the row
  // before it (the previous piece's or window's last) here. Results are the same for any
  // thread count.
  bool parse_window(const char* const window_end, bool final, bool read_ahead) {
    assert(final || (window_end != cursor_ && window_end[-1] == '\n'));
    (void) final;
    const std::size_t rows_before = take_.frame_numbers.size();
    std::size_t rows = cut_pieces(window_end, rows_before, false);
    const char* end = window_end;
    std::size_t over_line = 0;  // the line of the first row past the limit
    if (rows > row_limit()) {
      // Slots for every line would pass the limit: count the rows exactly (blank lines take
      // none) and parse up to the first row too many, so that an earlier error still wins.
      std::size_t line = line_number_;
      const char* over = nth_row(cursor_, window_end, row_limit() - rows_before + 1, line);
      if (over) {
        end = over;
        over_line = line;
      }
      rows = cut_pieces(end, rows_before, true);
    }
    make_room(rows);
    run_pieces(end, read_ahead && !over_line);
    if (!merge_pieces(rows_before)) return false;
    cursor_ = end;
    if (over_line) return fail_row_limit(over_line);
    return true;
  }

  // A line with something other than separators and spaces: a row (or an error).
  bool is_row_line(const char* p, const char* line_end) const {
    for (; p != line_end; ++p)
      if (!is_space(*p) && *p != sep_) return true;
    return false;
  }

  // Non-blank lines in [first, last).
  std::size_t count_rows(const char* first, const char* last) const {
    std::size_t n = 0;
    while (first != last) {
      const void* nl = std::memchr(first, '\n', static_cast<std::size_t>(last - first));
      const char* line_end = nl ? static_cast<const char*>(nl) : last;
      n += is_row_line(first, line_end);
      first = nl ? line_end + 1 : last;
    }
    return n;
  }

  // The start of the n-th (1-based) non-blank line in [first, last), `line` advanced to its
  // line number (from the line before `first`); NULL when there are fewer.
  const char* nth_row(const char* first, const char* last, std::size_t n, std::size_t& line) const {
    while (first != last) {
      ++line;
      const void* nl = std::memchr(first, '\n', static_cast<std::size_t>(last - first));
      const char* line_end = nl ? static_cast<const char*>(nl) : last;
      if (is_row_line(first, line_end) && --n == 0) return first;
      first = nl ? line_end + 1 : last;
    }
    return nullptr;
  }

  bool fail_row_limit(std::size_t line) {
    const std::size_t markers = take_.marker_names.size();
    return fail(line, 1,
                "more than " + std::to_string(row_limit()) + " rows, the reader's limit for " +
                    named_markers_text(markers) + " (at most " + std::to_string(options_.max_rows) +
                    " rows and " + std::to_string(options_.max_samples) +
                    " marker-frames); this is the first row past it");
  }

  // Cuts [cursor_, window_end) at newlines into pieces_, one per thread; returns the row count
  // their slots reach (from `rows_before`): one slot per line, or with `exact` per non-blank
  // line (slower, for windows near the row limit).
  std::size_t cut_pieces(const char* const window_end, std::size_t rows_before, bool exact) {
    const std::size_t min_piece = std::max<std::size_t>(options_.min_piece_bytes, 1);
    const std::size_t bytes = static_cast<std::size_t>(window_end - cursor_);
    std::size_t count =
        parallel_ ? std::min<std::size_t>(parallel_->threads(), bytes / min_piece) : 1;
    count = std::max<std::size_t>(count, 1);
    std::vector<Piece>& pieces = pieces_;
    pieces.assign(count, Piece{});
    const char* at = cursor_;
    for (std::size_t k = 0; k < count; ++k) {
      Piece& piece = pieces[k];
      piece.begin = at;
      if (k + 1 == count) {
        piece.end = window_end;
      } else {
        const char* cut = cursor_ + bytes * (k + 1) / count;
        const void* nl = std::memchr(cut, '\n', static_cast<std::size_t>(window_end - cut));
        piece.end = nl ? static_cast<const char*>(nl) + 1 : window_end;
      }
      at = piece.end;
    }
    // Each piece's lines and slots, counted on the pool: the count is the first pass over a
    // freshly mapped text, which costs its cache misses (6.4 MB: ~3 ms on one thread).
    auto count_piece = [&](Piece& piece) {
      piece.newlines = count_newlines(piece.begin, piece.end);
      const bool open_end = piece.end != piece.begin && piece.end[-1] != '\n';
      piece.max_rows =
          exact ? count_rows(piece.begin, piece.end) : piece.newlines + (open_end ? 1 : 0);
    };
    if (count == 1) count_piece(pieces[0]);
    else
      parallel_->for_each(count, 1, [&](std::size_t begin, std::size_t end, unsigned) {
        for (std::size_t k = begin; k < end; ++k) count_piece(pieces[k]);
      });
    std::size_t line = line_number_, row = rows_before;
    for (Piece& piece : pieces) {
      piece.first_line = line;
      piece.first_row = row;
      line += piece.newlines;
      row += piece.max_rows;
    }
    return row;
  }

  // Slots for every piece's rows (within the reserved capacity unless the streamed estimate
  // fell short: then grow by a quarter, not the vector's doubling, and never past the limit).
  void make_room(std::size_t row) {
    const std::size_t columns = take_.marker_names.size() * 3;
    const std::size_t limit = std::max(row, row_limit());
    BigVector<double>& positions = take_.positions;
    if (row * columns > positions.capacity())
      reserve_large(positions,
                    std::max(row * columns, std::min(limit * columns, positions.capacity() +
                                                                          positions.capacity() / 4 +
                                                                          1024 * columns)));
    if (row > take_.frame_numbers.capacity()) {
      const std::size_t grown = std::min(limit, take_.frame_numbers.capacity() * 5 / 4 + 1024);
      reserve_large(take_.frame_numbers, std::max(row, grown));
      reserve_large(take_.times, std::max(row, grown));
    }
    positions.resize(row * columns);
    take_.frame_numbers.resize(row);
    take_.times.resize(row);
  }

  // Parses the pieces, on the pool when there are several; item `count` (with read_ahead)
  // reads the next chunk behind the window.
  void run_pieces(const char* const window_end, bool read_ahead) {
    std::vector<Piece>& pieces = pieces_;
    const std::size_t count = pieces.size();
    auto run_piece = [&](Piece& piece) {
      piece.error.file = error_.file;
      piece.ok = (sep_ == ',') ? parse_piece<','>(piece) : parse_piece<'\t'>(piece);
    };
    const std::size_t items = count + (read_ahead ? 1 : 0);
    if (items == 1) {
      run_piece(pieces[0]);
      return;
    }
    parallel_->for_each(items, 1, [&](std::size_t begin, std::size_t end, unsigned) {
      for (std::size_t k = begin; k < end; ++k) {
        if (k == count) read_ahead_ok_ = source_->prefetch(window_end);
        else run_piece(pieces[k]);
      }
    });
  }

  // In file order: a piece's first row against the row before it, then the piece's own first
  // error (the first failing piece holds the file's first error); close up the gaps left by
  // blank lines.
  bool merge_pieces(std::size_t rows_before) {
    const std::size_t columns = take_.marker_names.size() * 3;
    BigVector<double>& positions = take_.positions;
    std::size_t write = rows_before;
    for (Piece& piece : pieces_) {
      if (piece.has_first && have_last_row_) {
        if (!check_order(last_row_, piece.first.time, piece.first.frame, piece.first.line,
                         piece.first.time_column, stats_, error_))
          return false;
      }
      if (!piece.ok) {
        error_ = std::move(piece.error);
        return false;
      }
      stats_.merge(piece.stats);
      for (const auto& [row, line] : piece.lines) add_frame_line(write + row, line);
      if (piece.rows > 0) {
        last_row_ = piece.last;
        have_last_row_ = true;
      }
      if (piece.first_row != write && piece.rows > 0) {
        std::memmove(positions.data() + write * columns,
                     positions.data() + piece.first_row * columns,
                     piece.rows * columns * sizeof(double));
        std::memmove(take_.frame_numbers.data() + write,
                     take_.frame_numbers.data() + piece.first_row, piece.rows * sizeof(long));
        std::memmove(take_.times.data() + write, take_.times.data() + piece.first_row,
                     piece.rows * sizeof(double));
      }
      write += piece.rows;
      line_number_ = piece.last_line;
    }
    positions.resize(write * columns);
    take_.frame_numbers.resize(write);
    take_.times.resize(write);
    return true;
  }

  // Frame `frame` is on `line`: a mark in Take::frame_lines unless the marks before say so already
  // (so the marks do not depend on where pieces were cut).
  void add_frame_line(std::size_t frame, std::size_t line) {
    std::vector<std::pair<std::size_t, std::size_t>>& marks = take_.frame_lines;
    if (!marks.empty() && marks.back().second + (frame - marks.back().first) == line) return;
    marks.emplace_back(frame, line);
  }

  // Fields past the named markers, from p (the start of the first) to the end of the line:
  // empty fields (trailing separators, spaces) are fine; numbers are data of markers the file
  // does not name (Motion Analysis writes them): checked like any field, counted, not kept.
  template <char Sep>
  bool parse_extra_fields(const char*& p, const char* end, const char* line_begin,
                          std::size_t line_number, RowStats& stats, TakeError& error) const {
    const std::size_t columns = take_.marker_names.size() * 3;
    std::size_t index = 0, data_fields = 0;  // fields past the markers; up to the last number
    const char* q = p;
    while (q != end && !is_eol(*q)) {
      double ignored = 0.0;
      const char* number_begin = nullptr;
      const char* field_end = nullptr;
      const NumberStatus status =
          parse_number_field<Sep>(q, end, ignored, &number_begin, &field_end);
      ++index;
      if (status > NumberStatus::empty) {
        return field_error(status, line_begin, line_number, number_begin, columns + index, error);
      }
      if (status == NumberStatus::ok) data_fields = index;
      q = field_end;
      if (q != end && *q == Sep) ++q;
    }
    p = q;
    if (data_fields > 0) {
      if (stats.extra_rows++ == 0) stats.extra_line = line_number;
      stats.extra_fields = std::max(stats.extra_fields, data_fields);
    }
    return true;
  }

  // Frame#: up to 18 digits inline, longer (or overflowing) ones through from_chars, then the
  // separator before Time; p is left after it.
  template <char Sep>
  ROMFACE_TRC_INLINE static bool parse_frame_field(const char*& p, const char* end,
                                                   const char* line_begin, std::size_t line_number,
                                                   long& frame, TakeError& error) {
    std::from_chars_result fr{p, std::errc()};
    {
      const char* q = p + (*p == '-');
      const char* const digits = q;
      unsigned long v = 0;
      while (q != end && static_cast<unsigned char>(*q - '0') < 10 && q - digits < 18) {
        v = v * 10 + static_cast<unsigned>(*q - '0');
        ++q;
      }
      if (q != digits && (q == end || static_cast<unsigned char>(*q - '0') >= 10)) {
        frame = (*p == '-') ? -static_cast<long>(v) : static_cast<long>(v);
        fr.ptr = q;
      } else {
        fr = std::from_chars(p, end, frame);
      }
    }
    if (fr.ec != std::errc()) {
      const char* stop = p;
      while (stop != end && *stop != Sep && !is_eol(*stop)) ++stop;
      return set_error(error, line_number, column(line_begin, p),
                       "frame number \"" + excerpt(span(p, stop)) + "\" is not an integer");
    }
    p = fr.ptr;
    while (p != end && *p == ' ') ++p;
    if (p == end || *p != Sep) {
      if (p == end || is_eol(*p)) {
        return set_error(error, line_number, column(line_begin, p),
                         "row ends after the frame number (no time)");
      }
      const char* stop = p;
      while (stop != end && *stop != Sep && !is_eol(*stop)) ++stop;
      const char* first = line_begin;
      while (*first == ' ') ++first;
      return set_error(error, line_number, column(line_begin, first),
                       "frame number \"" + excerpt(span(first, stop)) + "\" is not an integer");
    }
    ++p;
    return true;
  }

  // Time, which must be present.
  template <char Sep>
  ROMFACE_TRC_INLINE bool parse_time_field(const char*& p, const char* end, const char* line_begin,
                                           std::size_t line_number, double& time,
                                           TakeError& error) const {
    const char* number_begin = nullptr;
    const char* field_end = nullptr;
    const NumberStatus status = parse_number_field<Sep>(p, end, time, &number_begin, &field_end);
    if (status != NumberStatus::ok) {
      if (status == NumberStatus::empty) {
        return set_error(error, line_number, column(line_begin, number_begin), "time is missing");
      }
      if (status != NumberStatus::out_of_range)
        return field_error(status, line_begin, line_number, number_begin, 0, error);
    }
    if (status == NumberStatus::out_of_range || !(std::fabs(time) < kMaxTimeSeconds)) {
      const char* stop = number_begin;
      while (stop != end && *stop != Sep && !is_eol(*stop)) ++stop;
      return set_error(error, line_number, column(line_begin, number_begin),
                       "time \"" + excerpt(span(number_begin, stop)) +
                           "\" is beyond +-4294967296 s (2^32 s, the reader's limit)");
    }
    p = field_end;
    return true;
  }

  // The coordinates into out[0, columns): `fields` is how many were present (the rest are
  // NaN); fields past the named markers are checked and counted.
  template <char Sep>
  ROMFACE_TRC_INLINE bool parse_coordinates(const char*& p, const char* end, const char* line_begin,
                                            std::size_t line_number, double* out,
                                            std::size_t& fields, RowStats& stats,
                                            TakeError& error) const {
    const std::size_t columns = take_.marker_names.size() * 3;
    std::size_t c = 0;
    if (p != end && *p == Sep) {
      ++p;
      for (; c < columns; ++c) {
        const char* field_end = nullptr;
        // The usual field ([-]digits.digits, no spaces) inline; anything else (empty, NaN,
        // E-notation, padding, junk) through the general field parser, which is not inlined.
        if (!(end - p >= 24 && parse_swar<Sep>(p, out[c], &field_end))) {
          const char* number_begin = nullptr;
          const NumberStatus status =
              parse_number_field<Sep>(p, end, out[c], &number_begin, &field_end);
          if (status > NumberStatus::empty) {
            return field_error(status, line_begin, line_number, number_begin, c + 1, error);
          }
        }
        p = field_end;
        if (p != end && *p == Sep) {
          ++p;
        } else {
          ++c;
          break;
        }
      }
    }
    fields = c;
    if (c < columns) {
      std::fill(out + c, out + columns, kNaN);
    } else if (p != end && !is_eol(*p)) {
      if (!parse_extra_fields<Sep>(p, end, line_begin, line_number, stats, error)) return false;
    }
    return true;
  }

  // The line ending: LF or CRLF, or the end of the piece (an unterminated last row, which must
  // hold every field).
  ROMFACE_TRC_INLINE static bool end_row(const char*& p, const char* end, const char* line_begin,
                                         std::size_t line_number, std::size_t fields,
                                         std::size_t columns, TakeError& error) {
    if (p != end && *p == '\r') ++p;
    if (p != end && *p == '\n') {
      ++p;
    } else if (p != end) {
      return set_error(error, line_number, column(line_begin, p),
                       "unexpected carriage return inside a row");
    } else if (fields < columns) {
      return set_error(error, line_number, column(line_begin, p),
                       "file ends in the middle of a row (" + std::to_string(2 + fields) + " of " +
                           std::to_string(2 + columns) + " fields); is it truncated?");
    }
    return true;
  }

  // The rows of one piece; reads only the header's results (marker names) and the buffer.
  template <char Sep>
  bool parse_piece(Piece& piece) const {
    const std::size_t markers = take_.marker_names.size();
    const std::size_t columns = markers * 3;
    TakeError& error = piece.error;
    RowStats& stats = piece.stats;
    double* const positions = take_.positions.data();
    long* const frames = take_.frame_numbers.data();
    double* const times = take_.times.data();

    const char* p = piece.begin;
    const char* const end = piece.end;
    std::size_t line_number = piece.first_line;
    std::size_t row = piece.first_row;
    RowMark previous;  // the previous row of this piece (valid when row != piece.first_row)
    while (p != end) {
      ++line_number;
      const char* const line_begin = p;
      if (static_cast<unsigned char>(*p - '0') >= 10) {
        const int kind = classify_row_start(p, line_number, error);
        if (kind == 0) return false;
        if (kind == 1) {
          const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
          p = nl ? static_cast<const char*>(nl) + 1 : end;
          continue;
        }
        while (*p == ' ') ++p;
      }
      long frame = 0;
      double time = 0.0;
      std::size_t fields = 0;
      if (!parse_frame_field<Sep>(p, end, line_begin, line_number, frame, error) ||
          !parse_time_field<Sep>(p, end, line_begin, line_number, time, error) ||
          !parse_coordinates<Sep>(p, end, line_begin, line_number, positions + row * columns,
                                  fields, stats, error) ||
          !end_row(p, end, line_begin, line_number, fields, columns, error))
        return false;
      // Order against the previous row (the piece's first row is checked on merging).
      if (row != piece.first_row) {
        if (!(time > previous.time) || frame <= previous.frame || frame - 1 != previous.frame) {
          if (!check_order(previous, time, frame, line_number, time_column_of<Sep>(line_begin),
                           stats, error))
            return false;
        }
      } else {
        piece.first = RowMark{time, frame, line_number, time_column_of<Sep>(line_begin)};
        piece.has_first = true;
      }
      if (row == piece.first_row || line_number != previous.line + 1)
        piece.lines.emplace_back(row - piece.first_row, line_number);
      previous.time = time;
      previous.frame = frame;
      previous.line = line_number;
      frames[row] = frame;
      times[row] = time;
      ++row;
    }
    piece.rows = row - piece.first_row;
    piece.last_line = line_number;
    piece.last = previous;
    return true;
  }

  void check_counts() {
    if (take_.header_num_frames != static_cast<long>(take_.frame_count())) {
      warn(values_line_, "NumFrames is " + std::to_string(take_.header_num_frames) + " but " +
                             std::to_string(take_.frame_count()) +
                             " rows are present; using the rows");
    }
    if (take_.header_num_markers != static_cast<long>(take_.marker_count())) {
      warn(marker_line_, "NumMarkers is " + std::to_string(take_.header_num_markers) + " but " +
                             std::to_string(take_.marker_count()) +
                             " markers are named; using the names");
    }
  }

  static std::string rows_text(std::size_t n) {
    return std::to_string(n) + (n == 1 ? " row" : " rows");
  }

  // One warning per kind of odd row, at the first such row's line, with their count.
  void report_row_checks() {
    const RowStats& s = stats_;
    if (s.extra_rows > 0) {
      warn(s.extra_line, rows_text(s.extra_rows) + (s.extra_rows == 1 ? " holds" : " hold") +
                             " data past the " + named_markers_text(take_.marker_count()) +
                             ", the first here (up to " + std::to_string(s.extra_fields) +
                             " more fields: " + std::to_string((s.extra_fields + 2) / 3) +
                             " unnamed markers); only the named markers are read");
    }
    if (s.break_rows > 0) {
      warn(s.break_line, rows_text(s.break_rows) + (s.break_rows == 1 ? " breaks" : " break") +
                             " the Frame# sequence, the first here (Frame# " +
                             std::to_string(s.break_to) + " after " + std::to_string(s.break_from) +
                             "); frame numbers are kept as written");
    }
    if (s.repeat_rows > 0) {
      warn(s.repeat_line, rows_text(s.repeat_rows) + (s.repeat_rows == 1 ? " repeats" : " repeat") +
                              " the previous row's time, the first here (time " +
                              shortest_text(s.repeat_time) + "); kept as written");
    }
  }

  // Smallest step 10^-d (d <= 9) of which every time is a multiple: the Time column's rounding.
  static double time_resolution(const std::vector<double>& times) {
    for (int d = 0; d < 9; ++d) {
      const double scale = kPow10[d];
      bool all = true;
      for (const double t : times) {
        const double x = t * scale;
        if (std::fabs(x - std::nearbyint(x)) > 1e-6 + std::fabs(x) * 1e-15) {
          all = false;
          break;
        }
      }
      if (all) return 1.0 / scale;
    }
    return 1e-9;
  }

  // The Time column's regular step: the mean of the steps within 50% of the median step, robust
  // to repeated times, gaps and stray rows. `mean` 0 when there is none to compare (fewer than
  // two rows, mostly repeated times, steps so small that their rate overflows).
  struct RegularStep {
    double mean = 0.0;
    std::size_t regular = 0, runs = 0, steps = 0;  // regular steps, runs of them, all steps
  };
  static RegularStep regular_step(const std::vector<double>& times) {
    RegularStep r;
    if (times.size() < 2) return r;
    std::vector<double> steps(times.size() - 1);
    for (std::size_t i = 0; i + 1 < times.size(); ++i) steps[i] = times[i + 1] - times[i];
    r.steps = steps.size();
    const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
    std::nth_element(steps.begin(), middle, steps.end());
    const double median = *middle;
    if (!(median > 0.0)) return r;  // mostly repeated times
    double sum = 0.0;
    bool in_run = false;
    for (std::size_t i = 0; i + 1 < times.size(); ++i) {
      const double step = times[i + 1] - times[i];
      const bool ok = std::fabs(step - median) <= 0.5 * median;
      if (ok) {
        sum += step;
        ++r.regular;
        r.runs += in_run ? 0 : 1;
      }
      in_run = ok;
    }
    const double mean = sum / static_cast<double>(r.regular);
    if (std::isfinite(mean) && mean > 0.0 && std::isfinite(1.0 / mean)) r.mean = mean;
    return r;
  }

  // Steps more than 10% plus the Time column's rounding off the regular step (jitter, missing
  // rows): one warning at the first, with their count. A repeated time has its own warning, and
  // so does the step that catches up after it.
  void check_steps(const RegularStep& r) {
    const std::vector<double>& times = take_.times;
    if (!(r.mean > 0.0)) return;
    double tolerance = 0.1 * r.mean;
    const auto uneven = [&](std::size_t i) {  // the step into row i
      const double step = times[i] - times[i - 1];
      const bool after_repeat = i >= 2 && times[i - 1] == times[i - 2];
      return step != 0.0 && !after_repeat && std::fabs(step - r.mean) > tolerance;
    };
    std::size_t first = 0;
    for (std::size_t i = 1; i < times.size() && first == 0; ++i)
      if (uneven(i)) first = i;
    if (first == 0) return;  // the usual case: the rounding need not be found
    const double resolution = time_resolution(times);
    if (resolution > r.mean) return;  // times too coarse to tell the steps apart
    tolerance += resolution;
    std::size_t count = 0;
    double low = std::numeric_limits<double>::infinity(), high = 0.0;
    for (std::size_t i = first; i < times.size(); ++i) {
      if (!uneven(i)) continue;
      const double step = times[i] - times[i - 1];
      if (count++ == 0) first = i;
      low = std::min(low, step);
      high = std::max(high, step);
    }
    if (count == 0) return;
    std::string message = rows_text(count) + (count == 1 ? " steps" : " step") +
                          " unevenly in time, the first here (" +
                          number_text(times[first] - times[first - 1]) +
                          " s after the previous row; the Time column's regular step is " +
                          number_text(r.mean) + " s";
    if (count > 1)
      message += ", the uneven ones " + number_text(low) + " to " + number_text(high) + " s";
    warn(take_.line_of_frame(first),
         message +
             "); kept as written, but the gap fill and the low-pass treat the rows as evenly "
             "spaced");
  }

  // The rate the Time column implies against DataRate: the regular step. They agree within 1%
  // plus the Time column's rounding (a rounded time is off by up to half its last digit, so a
  // run of k steps by up to one digit in all).
  void check_rate(const RegularStep& r) {
    const std::vector<double>& times = take_.times;
    const double mean = r.mean;
    const std::size_t regular = r.regular, runs = r.runs;
    // Nothing to compare: fewer than 2 rows, mostly repeated times, steps too small.
    if (!(mean > 0.0)) return;
    const double header_step = 1.0 / take_.data_rate_hz;
    const double tolerance = 0.01 * header_step;
    if (std::fabs(mean - header_step) <= tolerance) return;
    // Rounding explains it only when the times are fine enough to tell the header's steps apart
    // (times in whole seconds at 60 Hz would mostly repeat: the median step would be 0).
    const double resolution = time_resolution(times);
    if (resolution <= header_step &&
        std::fabs(mean - header_step) <=
            tolerance + static_cast<double>(runs) * resolution / static_cast<double>(regular))
      return;
    double implied = 1.0 / mean;
    const double rounded =
        std::nearbyint(implied * 1e6) / 1e6;  // float noise off: 25, not 25.000000000000004
    if (std::fabs(rounded - implied) <= 1e-9 * implied) implied = rounded;
    const double header_rate = take_.data_rate_hz;
    std::string message =
        std::string(rate_key_) + " is " + number_text(header_rate) +
        " Hz but the Time column steps by " + number_text(mean) + " s (" + number_text(implied) +
        " Hz, the mean of the steps within 50% of the median step: " + std::to_string(regular) +
        " of " + std::to_string(r.steps) + "); ";
    if (options_.rate_from == RateSource::time) {
      take_.data_rate_hz = implied;
      message += "using the Time column, " + number_text(implied) + " Hz";
    } else {
      message += "using " + std::string(rate_key_) + ", " + number_text(header_rate) +
                 " Hz (--rate-from time would use " + number_text(implied) + " Hz)";
    }
    warn(values_line_, message);
  }

  const char* begin_;
  const char* end_;
  ChunkSource* source_;
  Parallel* parallel_;
  TrcReadOptions options_;
  std::vector<Piece> pieces_;
  bool read_ahead_ok_ = true;
  const char* cursor_ = nullptr;
  std::size_t line_number_ = 0;
  std::size_t values_line_ = 0;
  std::size_t marker_line_ = 0;
  char sep_ = '\t';                    // the field separator: tab, or comma ("PathFileType,")
  const char* rate_key_ = "DataRate";  // where take_.data_rate_hz came from
  RowStats stats_;                     // of the rows merged so far
  RowMark last_row_;                   // the last row merged so far
  bool have_last_row_ = false;
  Take& take_;
  TakeError& error_;
};

}  // namespace

std::optional<std::string> utf16_refusal(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  const auto unit = [&](std::size_t i, bool little) {
    return little ? bytes[i] | (bytes[i + 1] << 8) : (bytes[i] << 8) | bytes[i + 1];
  };
  const auto ascii_units = [&](std::size_t from, bool little, std::size_t count) {
    for (std::size_t i = from; i < from + 2 * count; i += 2)
      if (i + 1 >= size || unit(i, little) < 0x09 || unit(i, little) > 0x7e) return false;
    return true;
  };
  bool little = true;
  std::size_t start = 0;
  const char* mark = nullptr;
  if (size >= 2 && bytes[0] == 0xFF && bytes[1] == 0xFE) {
    mark = "FF FE";
  } else if (size >= 2 && bytes[0] == 0xFE && bytes[1] == 0xFF) {
    mark = "FE FF";
    little = false;
  } else if (!ascii_units(0, true, 4)) {
    little = false;
    if (!ascii_units(0, false, 4)) return std::nullopt;
  }
  if (mark) start = 2;
  if (mark && size >= 4 && bytes[2] == 0 && bytes[3] == 0) return std::nullopt;  // UTF-32 LE
  std::string first;  // the first characters after blanks, lower case, while ASCII
  for (std::size_t i = start; i + 1 < size && first.size() < 12; i += 2) {
    const unsigned c = static_cast<unsigned>(unit(i, little));
    if (first.empty() && (c == ' ' || c == '\t')) continue;
    if (c <= 0x20 || c > 0x7e) break;
    first += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  }
  const std::string text = std::string("UTF-16 ") + (little ? "little" : "big") + "-endian text (" +
                           (mark ? std::string("byte-order mark ") + mark : "no byte-order mark") +
                           ")";
  if (first == "pathfiletype")
    return "a TRC file in " + text +
           ": TRC files are read as UTF-8 (or ASCII) text; save it as UTF-8 (in Notepad: Save "
           "as, Encoding UTF-8)";
  return text +
         ", not a take: takes are C3D, .take, or TRC in UTF-8 (or ASCII) text; save a "
         "UTF-16 TRC as UTF-8";
}

bool parse_trc(std::string_view text, std::string_view file_name, Take& take, TakeError& error,
               Parallel* parallel, const TrcReadOptions& options) {
  Parser parser(text, file_name, take, error, nullptr, parallel, options);
  return parser.run();
}

namespace {

#ifdef ROMFACE_TRC_MAP_FILES
// A regular file smaller than `whole_file_bytes`, mapped read-only with its pages populated in
// one call: it is parsed in place as a text in memory, with no copy, no buffer to zero and no
// serial read before the threads start (6.4 MB: ~1 ms less than reading it whole). Unmapped on
// destruction. `text` stays empty when the file is not mapped (a pipe, an empty or a big file,
// a failed mmap): the caller then reads it.
class MappedFile {
 public:
  MappedFile(const std::string& path, std::size_t whole_file_bytes) {
    // Only a regular file is opened here: opening a FIFO to look at it, then closing it, would
    // let its writer meet no reader (SIGPIPE) before the caller opens it again to read it.
    struct stat before {};
    if (::stat(path.c_str(), &before) != 0 || !S_ISREG(before.st_mode)) return;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0 &&
        static_cast<unsigned long long>(st.st_size) < whole_file_bytes) {
      const std::size_t size = static_cast<std::size_t>(st.st_size);
      int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
      flags |= MAP_POPULATE;
#endif
      void* p = ::mmap(nullptr, size, PROT_READ, flags, fd, 0);
      if (p != MAP_FAILED) {
        data_ = p;
        size_ = size;
      }
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(data_, size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view text() const { return {static_cast<const char*>(data_), size_}; }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
};
#endif

}  // namespace

bool load_trc(const std::string& path, Take& take, TakeError& error, Parallel* parallel,
              const TrcReadOptions& options) {
  error = TakeError{};
  error.file = path;
#ifdef ROMFACE_TRC_MAP_FILES
  {
    const MappedFile mapped(path, options.whole_file_bytes);
    if (!mapped.text().empty())
      return parse_trc(mapped.text(), path, take, error, parallel, options);
  }
#endif
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    error.message = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  // The header is parsed from the first buffer, which holds its 5 lines (or the whole file);
  // the rows are then parsed chunk by chunk.
  ChunkSource source(f, options.whole_file_bytes);
  bool read_ok = source.refill(source.data());
  while (read_ok && !source.eof() &&
         std::count(source.data(), source.data() + source.size(), '\n') < 5)
    read_ok = source.refill(source.data());
  bool ok = false;
  if (!read_ok) {
    error.message = std::string("read error: ") + std::strerror(errno);
  } else {
    Parser parser(std::string_view(source.data(), source.size()), path, take, error, &source,
                  parallel, options);
    ok = parser.run();
  }
  std::fclose(f);
  return ok;
}

}  // namespace romface::tools
