// The take writers shared by `convert`, `clean -o` and `profile --clean-out`.
#include "take_output.h"

#include <cmath>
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
}

namespace {

// `release`: the take's own positions, freed once converted. The runtime serialises the take and
// write_file_atomic writes it like every other output, so --sync (sync_outputs()) decides whether
// it is fsync'ed: romface_take_save_file would always sync.
void save_baked(const std::string& path, const tools::Take& take, bool cleaned,
                tools::BigVector<double>* release, const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  std::string why;
  tools::BakedTake baked = tools::make_baked_take(take, cleaned, why, release);
  if (!baked) throw DataError{path + ": " + why};
  std::size_t size = 0;
  romface_take_save_memory(baked.get(), nullptr, 0, &size);
  tools::BigVector<uint8_t> bytes(size);
  if (romface_take_save_memory(baked.get(), bytes.data(), bytes.size(), &size) != ROMFACE_OK)
    throw DataError{path + ": the take could not be serialised"};
  baked.reset();  // the floats are in `bytes` now
  write_file_atomic(path, [&bytes](const tools::ByteSink& sink, std::string&) {
    return sink(bytes.data(), bytes.size());
  });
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
