#include "take_flags.h"

#include <sys/stat.h>

#include <cstdio>

#include "cli_io.h"
#include "command.h"

namespace romface::cli {

void add_take_read_flags(CLI::App& app, TakeReadFlags& flags) {
  const std::string group = "Reading the take (TRC, C3D or .take, told apart by content)";
  flags.subject_option =
      app.add_option("--subject", flags.subject,
                     "C3D: keep only this subject's points, their labels without the "
                     "\"NAME:\" prefix (for a file with several subjects)")
          ->type_name("NAME")
          ->group(group);
  flags.rate_from_option =
      app.add_option("--rate-from", flags.rate_from,
                     "TRC: when the Time column's steps disagree with DataRate, take the rate "
                     "from the header (default) or from the Time column")
          ->type_name("header|time")
          ->check(CLI::IsMember({"header", "time"}))
          ->group(group);
  flags.keep_origin_option =
      app.add_flag("--keep-origin", flags.keep_origin,
                   "C3D: keep samples at exactly (0, 0, 0) as data (by default they are missing, "
                   "as many C3D writers store an unseen marker)")
          ->group(group);
}

tools::TakeReadOptions take_read_options(const TakeReadFlags& flags) {
  tools::TakeReadOptions options;
  options.rate_from =
      flags.rate_from == "time" ? tools::RateSource::time : tools::RateSource::header;
  options.subject = flags.subject;
  options.origin_is_missing = !flags.keep_origin;
  return options;
}

namespace {
bool given(const CLI::Option* option) { return option && option->count() > 0; }
}  // namespace

std::optional<tools::TakeFormat> sniff_take_format(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;  // a pipe
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return std::nullopt;
  unsigned char head[512];
  const std::size_t got = std::fread(head, 1, sizeof head, file);
  std::fclose(file);
  return tools::detect_take_format(head, got);
}

void print_take_warnings(const std::string& path, const tools::Take& take,
                         const TakeReadFlags& flags) {
  const char* format = tools::format_name(take.format);
  if (take.format != tools::TakeFormat::c3d) {
    if (given(flags.subject_option))
      std::fprintf(stderr, "warning: --subject is for C3D files; %s is %s: ignored\n", path.c_str(),
                   format);
    if (given(flags.keep_origin_option))
      std::fprintf(stderr, "warning: --keep-origin is for C3D files; %s is %s: ignored\n",
                   path.c_str(), format);
  }
  if (take.format != tools::TakeFormat::trc && given(flags.rate_from_option))
    std::fprintf(stderr, "warning: --rate-from is for TRC files; %s is %s: ignored\n", path.c_str(),
                 format);
  for (const std::string& warning : take.warnings)
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
}

tools::Take read_take(const std::string& path, const TakeReadFlags& flags, bool need_frames) {
  tools::Take take;
  tools::TakeError error;
  if (!tools::load_take(path, take, error, take_read_options(flags), &worker_pool()))
    throw DataError{error.to_string()};
  print_take_warnings(path, take, flags);
  if (need_frames && take.frame_count() == 0) throw DataError{path + ": the take has no frames"};
  return take;
}

}  // namespace romface::cli
