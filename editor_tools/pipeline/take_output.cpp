// The take writers shared by `convert`, `clean -o` and `profile --clean-out`.
#include "take_output.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "big_alloc.h"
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

void write_c3d_output(OutputSet& outputs, const std::string& path, const tools::Take& take) {
  outputs.write(path, [&take](const tools::ByteSink& sink, std::string& why) {
    return tools::write_c3d(take, sink, why);
  });
  for (const std::string& loss : tools::c3d_write_losses(take))
    std::fprintf(stderr, "warning: %s: %s\n", path.c_str(), loss.c_str());
}

namespace {

// `release`: the take's own positions, freed once converted. The encoded bytes replace the
// floats before they are written (peak: the floats and the bytes, less than the doubles).
void save_baked(OutputSet& outputs, const std::string& path, const tools::Take& take, bool cleaned,
                tools::BigVector<double>* release) {
  std::string why, times_replaced;
  tools::BakedTake baked = tools::make_baked_take(take, cleaned, why, release, &times_replaced);
  if (!baked) throw DataError{path + ": " + why};
  if (!times_replaced.empty())
    std::fprintf(stderr, "warning: %s: the times are %s\n", path.c_str(), times_replaced.c_str());
  std::size_t size = 0;
  tools::BigVector<unsigned char> bytes;
  if (romface_take_save_memory(baked.get(), nullptr, 0, &size) == ROMFACE_OK) bytes.resize(size);
  if (romface_take_save_memory(baked.get(), bytes.data(), bytes.size(), &size) != ROMFACE_OK)
    throw DataError{path + ": cannot encode the take"};
  baked.reset();
  outputs.write(path, [&bytes](const tools::ByteSink& sink, std::string&) {
    return sink(bytes.data(), bytes.size());
  });
}

}  // namespace

void write_baked_take(OutputSet& outputs, const std::string& path, tools::Take& take, bool cleaned,
                      bool release) {
  save_baked(outputs, path, take, cleaned, release ? &take.positions : nullptr);
}

void write_take_output(OutputSet& outputs, const std::string& path, const tools::Take& take,
                       tools::TakeFormat format, int decimals, bool cleaned) {
  switch (format) {
    case tools::TakeFormat::trc:
      write_trc_output(outputs, path, take, decimals);
      return;
    case tools::TakeFormat::c3d:
      write_c3d_output(outputs, path, take);
      return;
    case tools::TakeFormat::baked:
      save_baked(outputs, path, take, cleaned, nullptr);
      return;
  }
}

}  // namespace romface::pipeline
