// The take writers shared by `convert`, `clean -o` and `profile --clean-out`.
#include "take_output.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "c3d.h"
#include "cli_io.h"
#include "errors.h"
#include "romface/romface.h"
#include "take_io.h"
#include "trc_output.h"

namespace romface::pipeline {

tools::TakeFormat output_take_format(const std::string& path, const std::string& option) {
  const std::optional<tools::TakeFormat> format = tools::take_format_for_path(path);
  if (!format)
    throw UsageError{option + " " + path +
                     ": unknown take format: the name must end in .trc, .c3d or .take"};
  return *format;
}

void write_c3d_atomic(const std::string& path, const tools::Take& take,
                      const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  write_file_atomic(path, [&take](const tools::ByteSink& sink, std::string& why) {
    return tools::write_c3d(take, sink, why);
  });
  for (const std::string& loss : tools::c3d_write_losses(take))
    std::fprintf(stderr, "warning: %s: %s\n", path.c_str(), loss.c_str());
}

namespace {

// `release`: the take's own positions, freed once converted.
void save_baked(const std::string& path, const tools::Take& take, bool cleaned,
                tools::BigVector<double>* release, const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  std::string why, times_replaced;
  const tools::BakedTake baked =
      tools::make_baked_take(take, cleaned, why, release, &times_replaced);
  if (!baked) throw DataError{path + ": " + why};
  if (!times_replaced.empty())
    std::fprintf(stderr, "warning: %s: the times are %s\n", path.c_str(), times_replaced.c_str());
  romface_error error{};
  if (romface_take_save_file(baked.get(), path.c_str(), &error) != ROMFACE_OK)
    throw DataError{error.message};  // the runtime's message names the file
}

}  // namespace

void write_baked_take(const std::string& path, tools::Take& take, bool cleaned, bool release,
                      const std::vector<std::string>& inputs) {
  save_baked(path, take, cleaned, release ? &take.positions : nullptr, inputs);
}

void write_take_atomic(const std::string& path, const tools::Take& take, tools::TakeFormat format,
                       int decimals, bool cleaned, const std::vector<std::string>& inputs) {
  switch (format) {
    case tools::TakeFormat::trc:
      write_trc_atomic(path, take, decimals, inputs);
      return;
    case tools::TakeFormat::c3d:
      write_c3d_atomic(path, take, inputs);
      return;
    case tools::TakeFormat::baked:
      save_baked(path, take, cleaned, nullptr, inputs);
      return;
  }
}

}  // namespace romface::pipeline
