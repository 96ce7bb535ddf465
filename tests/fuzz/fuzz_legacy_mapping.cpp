// libFuzzer target: the thesis' legacy mapping importer (editor_tools/pipeline/legacy_mapping.h,
// `romface mapping import`): any bytes as the tab-separated text. A text it refuses gets a
// DataError "fuzz.txt:LINE:COLUMN: ..."; bones it accepts are converted to a mapping (with the
// mirror-name and jaw rules) that the runtime must load, as `mapping import` requires before it
// writes. Any other exception is a crash. Seeds: tests/data/thesis (make_seeds.sh).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "errors.h"
#include "fuzz_support.h"
#include "legacy_mapping.h"
#include "mapping_json.h"
#include "romface/romface.h"

namespace pipeline = romface::pipeline;

namespace {

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    std::vector<pipeline::LegacyBone> bones;
    try {
      bones = pipeline::parse_legacy_mapping(text, "fuzz.txt");
    } catch (const pipeline::DataError& e) {
      FUZZ_CHECK_MSG(e.message.rfind("fuzz.txt:", 0) == 0, e.message);
      return 0;
    }
    FUZZ_CHECK(!bones.empty());
    for (const pipeline::LegacyBone& bone : bones) {
      FUZZ_CHECK(bone.line >= 1);
      for (int a = 0; a < 3; ++a) FUZZ_CHECK(bone.min[a] <= bone.max[a]);
      (void)pipeline::mirror_names(bone.bone);
    }
    const pipeline::LegacyImport imported =
        pipeline::import_legacy_mapping(bones, "fuzz.txt", (size & 1) ? "rom" : "rom_thesis");
    const std::string json = pipeline::dump_mapping_json(imported.mapping);
    romface_mapping* mapping = nullptr;
    romface_error error;
    FUZZ_CHECK_MSG(romface_mapping_load_memory(json.data(), json.size(), nullptr, &mapping,
                                               &error) == ROMFACE_OK,
                   error.message);
    FUZZ_CHECK(romface_mapping_bone_count(mapping) == bones.size());
    romface_mapping_destroy(mapping);
  } catch (...) {
    romface::fuzz::unexpected_exception("legacy mapping import");
  }
  return 0;
}
