// Writes fuzz_take seeds: each TRC, C3D or .take given, saved as a .take (the runtime's baked
// format) with the cleaned flag on every other one. Usage: take_seeds <out-dir> TAKE...
#include <cstdio>
#include <string>

#include "take_io.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: take_seeds <out-dir> TAKE...\n");
    return 2;
  }
  int written = 0;
  for (int i = 2; i < argc; ++i) {
    romface::tools::Take take;
    romface::tools::TakeError error;
    if (!romface::tools::load_take(argv[i], take, error)) {
      std::fprintf(stderr, "take_seeds: skipped %s\n", error.to_string().c_str());
      continue;
    }
    romface::tools::TakeWriteOptions options;
    options.cleaned = (i % 2) == 0;
    const std::string out = std::string(argv[1]) + "/seed" + std::to_string(i - 1) + ".take";
    if (!romface::tools::save_take(out, take, error, options)) {
      std::fprintf(stderr, "take_seeds: %s\n", error.to_string().c_str());
      return 1;
    }
    ++written;
  }
  std::printf("take_seeds: %d seeds in %s\n", written, argv[1]);
  return 0;
}
