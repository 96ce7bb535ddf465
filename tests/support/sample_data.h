// The bundled sample data (samples/data, set as ROMFACE_SAMPLE_DATA_DIR by tests/CMakeLists.txt)
// and the messages the tests of several readers expect: one place for each.
#pragma once

#include <string>

#ifndef ROMFACE_SAMPLE_DATA_DIR
#error "ROMFACE_SAMPLE_DATA_DIR (the samples/data folder) is set by tests/CMakeLists.txt"
#endif

namespace romface_test {

inline const std::string kSampleData = ROMFACE_SAMPLE_DATA_DIR;
// The MakeHuman head (CC0), its AnimFace profile and the hand-made mapping between them.
inline const std::string kSampleModel = kSampleData + "/makehuman/makehuman_head_default_rig.glb";
inline const std::string kSampleProfile = kSampleData + "/animface.profile.json";
inline const std::string kSampleMapping = kSampleData + "/animface-makehuman.mapping.json";
// The AnimFace takes' folder (with the trailing slash) and its jaw take, as TRC and as .take.
inline const std::string kSampleTakes = kSampleData + "/animface/";
inline const std::string kSampleJawTrc = kSampleTakes + "AnimFace_JawMoCap.trc";
inline const std::string kSampleJawTake = kSampleTakes + "AnimFace_JawMoCap.take";

// Every JSON reader's refusal past its depth limit (runtime/src/json_reader.h,
// editor_tools/pipeline/json_input.h, the glTF reader).
inline constexpr const char* kJsonTooDeep = "arrays and objects nested deeper than 1000 levels";

}  // namespace romface_test
