// `romface clean TAKE.trc -o OUT.trc [cleaning flags]`: gap fill, low-pass, head stabilisation
// and jaw removal (the last two through the runtime), with per-step statistics. `--profile`
// cleans exactly as a profile was built (its cleaning block and reference positions);
// `--take-out` also writes the runtime's baked-take format.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cleaning_flags.h"
#include "cli_io.h"
#include "command.h"
#include "profile_cleaning.h"
#include "romface/romface.h"

namespace romface::cli {
namespace {

struct CleanOptions {
  std::string take_path;
  std::string out_path;
  std::string take_out_path;
  std::string profile_path;
  int decimals = 6;
  bool json = false;
  CleaningFlags flags;
};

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

// Appends `value` as format_trc writes it: fixed with `decimals` (< 0: shortest round trip),
// falling back to the shortest form when fixed does not fit.
char* put_number(char* at, char* end, double value, int decimals) {
  // Fast path, byte-identical to to_chars: scale to an integer and print it, unless the scaled
  // value sits so near a rounding tie that the product's own rounding could decide it.
  static const double kScale[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  static const unsigned long long kScaleInt[] = {1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull,
                                                 1000000ull, 10000000ull, 100000000ull, 1000000000ull};
  if (decimals >= 0 && decimals <= 9 && std::abs(value) < 1e15 / kScale[decimals]) {
    const double scaled = std::abs(value) * kScale[decimals];
    const double whole = std::floor(scaled);
    const double fraction = scaled - whole;
    if (std::abs(fraction - 0.5) > 8 * scaled * 2.220446049250313e-16 + 1e-300) {
      const unsigned long long n = static_cast<unsigned long long>(whole) + (fraction > 0.5 ? 1 : 0);
      if (std::signbit(value)) *at++ = '-';
      const unsigned long long unit = kScaleInt[decimals];
      at = std::to_chars(at, end, n / unit).ptr;
      if (decimals > 0) {
        *at++ = '.';
        unsigned long long rest = n % unit;
        for (int d = decimals - 1; d >= 0; --d) {
          at[d] = static_cast<char>('0' + rest % 10);
          rest /= 10;
        }
        at += decimals;
      }
      return at;
    }
  }
  std::to_chars_result r = decimals < 0 ? std::to_chars(at, end, value)
                                        : std::to_chars(at, end, value, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) r = std::to_chars(at, end, value);
  return r.ptr;
}

// Writes the take exactly as format_trc formats it (tests compare the bytes), a row at a time
// into a reused buffer, to a temporary file renamed over `path`: no full text copy of a long
// take, and no half-written file on failure.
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

struct TakeDeleter {
  void operator()(romface_take* take) const { romface_take_destroy(take); }
};

// The runtime's baked-take format, flagged cleaned. Frees the take's doubles first (the floats
// are the only copy left), so a long take never exists three times over.
void write_baked_take(const std::string& path, tools::Take& take,
                      const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  std::vector<float> markers(take.positions.size());
  for (std::size_t i = 0; i < markers.size(); ++i) markers[i] = static_cast<float>(take.positions[i]);
  tools::BigVector<double>().swap(take.positions);
  std::vector<const char*> names;
  for (const std::string& name : take.marker_names) names.push_back(name.c_str());
  bool increasing = true;
  for (std::size_t f = 0; f < take.times.size(); ++f)
    increasing = increasing && std::isfinite(take.times[f]) && (f == 0 || take.times[f] >= take.times[f - 1]);
  romface_take_desc desc{};
  desc.marker_count = names.size();
  desc.marker_names = names.data();
  desc.frame_count = take.frame_count();
  desc.rate_hz = take.data_rate_hz;
  desc.times = increasing ? take.times.data() : nullptr;
  desc.markers = markers.data();
  desc.units = tools::unit_name(take.units);
  desc.flags = ROMFACE_TAKE_CLEANED;
  romface_take* created = nullptr;
  romface_error error{};
  if (romface_take_create(&desc, &created, &error) != ROMFACE_OK)
    throw DataError{path + ": " + error.message};
  std::unique_ptr<romface_take, TakeDeleter> baked(created);
  std::vector<float>().swap(markers);
  if (romface_take_save_file(baked.get(), path.c_str(), &error) != ROMFACE_OK)
    throw DataError{path + ": " + error.message};
}

int run_clean(CleanOptions& o) {
  keep_heap_for_batch_work();
  if (o.out_path.empty() && o.take_out_path.empty())
    throw UsageError{"nothing to write: give -o OUT.trc and/or --take-out OUT.take"};
  std::vector<std::string> inputs{o.take_path};
  if (!o.profile_path.empty()) inputs.push_back(o.profile_path);
  if (!o.out_path.empty()) refuse_to_overwrite_inputs(o.out_path, inputs);
  if (!o.take_out_path.empty()) refuse_to_overwrite_inputs(o.take_out_path, inputs);
  if (!o.out_path.empty() && o.out_path == o.take_out_path)
    throw UsageError{"-o and --take-out name the same file " + o.out_path};

  tools::CleanSettings settings;
  LoadedProfile profile;
  if (!o.profile_path.empty()) {
    if (any_cleaning_flag_given(o.flags))
      throw UsageError{"--profile brings its own cleaning settings: give either --profile or "
                       "cleaning flags, not both"};
    profile = load_profile(o.profile_path);
    const auto cleaning = profile.json.find("cleaning");
    std::string error;
    if (cleaning != profile.json.end() && !cleaning->is_null() &&
        !tools::cleaning_from_json(*cleaning, settings, error))
      throw DataError{o.profile_path + ": " + error};
  } else {
    settings = cleaning_settings(o.flags);
  }

  tools::Parallel& pool = worker_pool();
  tools::Take take = load_take(o.take_path);
  timing_lap("parse");
  for (const std::string& warning : take.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  tools::CleanReport report;
  std::string error;
  {
    Progress progress("cleaning " + o.take_path, take.frame_count());
    const tools::ProgressFn on_progress = [&progress](std::size_t done, std::size_t) {
      progress.update(done);
    };
    if (!tools::clean_take(take, settings, o.profile_path.empty() ? nullptr : &profile.json,
                           report, error, on_progress, &pool))
      throw DataError{o.take_path + ": " + error};
  }
  timing_lap("clean");
  if (!o.out_path.empty()) write_trc_atomic(o.out_path, take, o.decimals, inputs);
  timing_lap("write");
  if (o.json) {
    std::fputs(clean_report_json(take, settings, report).c_str(), stdout);
  } else {
    std::printf("%s: %zu frames, %zu markers, %g Hz, %s\n", o.take_path.c_str(), take.frame_count(),
                take.marker_count(), take.data_rate_hz, tools::unit_name(take.units));
    if (!o.profile_path.empty()) std::printf("  settings and references of %s\n", o.profile_path.c_str());
    print_clean_report(stdout, take, settings, report);
  }
  if (!o.take_out_path.empty()) write_baked_take(o.take_out_path, take, inputs);
  if (!o.json) {
    if (!o.out_path.empty()) std::printf("wrote %s\n", o.out_path.c_str());
    if (!o.take_out_path.empty()) std::printf("wrote %s\n", o.take_out_path.c_str());
  }
  return kExitOk;
}

const Registration registration(20, [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "clean", "Clean a take: gap fill, low-pass, head stabilisation, jaw removal (in this "
               "order), and print what each step did");
  sub->footer(
      "Examples:\n"
      "  romface clean take.trc -o take.clean.trc --max-gap 10 --cutoff 10 "
      "--stable-preset facerobot --jaw-preset facerobot\n"
      "  romface clean take.trc -o take.clean.trc --profile actor.profile.json "
      "--take-out take.take");
  auto o = std::make_shared<CleanOptions>();
  sub->add_option("take", o->take_path, "The take (TRC)")->required()->type_name("TAKE.trc");
  sub->add_option("-o,--output", o->out_path, "Write the cleaned take (TRC)")->type_name("OUT.trc");
  sub->add_option("--take-out", o->take_out_path,
                  "Also write the cleaned take in the runtime's baked-take format (flagged "
                  "cleaned)")
      ->type_name("OUT.take");
  sub->add_option("--profile", o->profile_path,
                  "Clean exactly as this profile was built: its cleaning block and reference "
                  "positions (no cleaning flags then)")
      ->type_name("PROFILE.json");
  sub->add_option("--decimals", o->decimals, "Decimals of the written positions (default 6)")
      ->check(CLI::Range(0, 12));
  sub->add_flag("--json", o->json, "Print the statistics as one JSON object");
  add_cleaning_flags(*sub, o->flags);
  add_rest_flags(*sub, o->flags);
  return Command{sub, [o] { return run_clean(*o); }};
});

}  // namespace
}  // namespace romface::cli
