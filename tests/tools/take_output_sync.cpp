// Every take output obeys --sync (sync_outputs()) alike: the .take writer as the TRC and C3D ones.
// This executable defines fsync() itself, so the calls the writers make (editor_tools/io's atomic
// writer, and the runtime's romface_take_save_file were it still used) land here and are counted;
// the files are still written and closed as usual.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <string>
#include <utility>

#include "cli_io.h"
#include "errors.h"
#include "romface/romface.h"
#include "output_set.h"
#include "take_output.h"
#include "temp_dir.h"

namespace {
std::atomic<int> g_fsync_calls{0};
}  // namespace

// Replaces the C library's fsync in this executable (the writers are linked into it statically).
extern "C" int fsync(int) {
  ++g_fsync_calls;
  return 0;
}

namespace {

const romface_test::TempDir kTemp("take_output_sync");

romface::tools::Take small_take() {
  romface::tools::Take take;
  take.marker_names = {"Chin", "Nose"};
  take.data_rate_hz = 120.0;
  take.camera_rate_hz = 120.0;
  take.resize(30, 2);
  for (std::size_t f = 0; f < 30; ++f) {
    take.frame_numbers[f] = long(f) + 1;
    take.times[f] = double(f) / 120.0;
    for (std::size_t i = 0; i < 6; ++i) take.positions[f * 6 + i] = double(f) + 0.25 * double(i);
  }
  return take;
}

// fsync calls made by `write` with --sync set to `sync`.
template <typename Write>
int fsyncs_of(bool sync, Write write) {
  romface::pipeline::set_sync_outputs(sync);
  const int before = g_fsync_calls.load();
  write();
  romface::pipeline::set_sync_outputs(false);
  return g_fsync_calls.load() - before;
}

}  // namespace

TEST_CASE("take output: the .take writer fsyncs only with --sync, as the TRC and C3D writers do") {
  using romface::tools::TakeFormat;
  for (const auto& [format, name] : {std::pair{TakeFormat::baked, "out.take"},
                                     std::pair{TakeFormat::trc, "out.trc"},
                                     std::pair{TakeFormat::c3d, "out.c3d"}}) {
    const std::string path = kTemp.file(name);
    INFO(path);
    const romface::tools::Take take = small_take();
    const auto write = [&] {
      romface::pipeline::OutputSet outputs;
      romface::pipeline::write_take_output(outputs, path, take, format, 6, true);
      outputs.commit();
    };
    CHECK(fsyncs_of(false, write) == 0);
    CHECK(fsyncs_of(true, write) >= 1);
  }
  // write_baked_take (clean --take-out, bake --take-out), releasing the take's positions.
  const std::string path = kTemp.file("released.take");
  romface::tools::Take take = small_take();
  const auto write_baked = [&](bool release) {
    romface::pipeline::OutputSet outputs;
    romface::pipeline::write_baked_take(outputs, path, take, true, release);
    outputs.commit();
  };
  CHECK(fsyncs_of(false, [&] { write_baked(true); }) == 0);
  CHECK(take.positions.empty());
  take = small_take();
  CHECK(fsyncs_of(true, [&] { write_baked(false); }) >= 1);
}

TEST_CASE("take output: the .take written without the runtime's writer loads as the same take") {
  const std::string path = kTemp.file("same.take");
  const romface::tools::Take take = small_take();
  {
    romface::pipeline::OutputSet outputs;
    romface::pipeline::write_take_output(outputs, path, take, romface::tools::TakeFormat::baked, 6,
                                         true);
    outputs.commit();
  }
  romface_take* loaded = nullptr;
  romface_error error{};
  REQUIRE(romface_take_load_file(path.c_str(), nullptr, &loaded, &error) == ROMFACE_OK);
  CHECK(romface_take_frame_count(loaded) == 30);
  CHECK(romface_take_marker_count(loaded) == 2);
  CHECK(std::string(romface_take_marker_name(loaded, 1)) == "Nose");
  CHECK(romface_take_rate_hz(loaded) == 120.0);
  CHECK((romface_take_flags(loaded) & ROMFACE_TAKE_CLEANED) != 0);
  CHECK(romface_take_frame_time(loaded, 29) == Approx(29.0 / 120.0));
  CHECK(romface_take_frame_markers(loaded, 29)[5] == Approx(29.0 + 1.25));
  romface_take_destroy(loaded);
  // A folder that does not exist: the tools' message, nothing left behind.
  const std::string missing = kTemp.file("no-such-folder/x.take");
  try {
    romface::pipeline::OutputSet outputs;
    romface::pipeline::write_take_output(outputs, missing, take,
                                         romface::tools::TakeFormat::baked, 6, true);
    outputs.commit();
    FAIL("no error");
  } catch (const romface::pipeline::DataError& e) {
    CHECK(e.message == missing + ": cannot write: No such file or directory (folder " +
                           kTemp.file("no-such-folder") + ")");
  }
}
