// libFuzzer entry for the TRC reader (editor_tools/io/trc.h). Every input is parsed on one
// thread and on a 2-thread pool cut into pieces of any size (min_piece_bytes 1, so even a tiny
// input is split between the threads); both must give the same take, warnings and error. A take
// that parses must have consistent sizes, finite times that never decrease, positions that are
// finite or NaN (missing), and a positive finite rate. The size's lowest bit picks
// --rate-from header or time.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "parallel.h"
#include "trc.h"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void check_take(const romface::tools::Take& take) {
  const std::size_t frames = take.frame_count(), markers = take.marker_count();
  check(markers > 0);
  check(take.times.size() == frames);
  check(take.positions.size() == frames * markers * 3);
  check(std::isfinite(take.data_rate_hz) && take.data_rate_hz > 0.0);
  for (std::size_t f = 0; f < frames; ++f) {
    check(std::isfinite(take.times[f]));
    if (f > 0) check(take.times[f] >= take.times[f - 1]);
  }
  for (const double v : take.positions) check(!std::isinf(v));
  for (const std::string& name : take.marker_names) check(!name.empty());
}

void check_same(const romface::tools::Take& a, const romface::tools::Take& b) {
  check(a.marker_names == b.marker_names);
  check(a.frame_numbers == b.frame_numbers);
  check(a.times == b.times);
  check(a.warnings == b.warnings);
  check(a.data_rate_hz == b.data_rate_hz);
  check(a.positions.size() == b.positions.size());
  for (std::size_t i = 0; i < a.positions.size(); ++i) check(same(a.positions[i], b.positions[i]));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static romface::tools::Parallel pool(2);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  romface::tools::TrcReadOptions options;
  options.rate_from = (size & 1) ? romface::tools::RateSource::time : romface::tools::RateSource::header;
  options.min_piece_bytes = 1;

  romface::tools::Take serial, threaded;
  romface::tools::TakeError serial_error, threaded_error;
  const bool ok = romface::tools::parse_trc(text, "fuzz.trc", serial, serial_error, nullptr, options);
  const bool threaded_ok =
      romface::tools::parse_trc(text, "fuzz.trc", threaded, threaded_error, &pool, options);
  check(ok == threaded_ok);
  if (ok) {
    check_take(serial);
    check_same(serial, threaded);
  } else {
    check(serial_error.to_string() == threaded_error.to_string());
    check(serial_error.file == "fuzz.trc");
    check(!serial_error.message.empty());
    check(serial_error.line >= 1 && serial_error.column >= 1);
  }
  return 0;
}
