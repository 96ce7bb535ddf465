// The thesis' mapping text format (Foley 2012, Appendix B): one bone per line, tab-separated
//   BoneNames MarkerNames Positional Rotational minX maxX minY maxY minZ maxZ
// limits in metres, model space; an optional header line starting with "BoneNames". Converted to
// a "romface.mapping" document with model-space limits, with a warning for each quirk of the
// thesis' data (see import_legacy_mapping).
#pragma once

#include <string>
#include <vector>

#include "mapping_json.h"

namespace romface::pipeline {

struct LegacyBone {
  std::string bone;
  std::string marker;
  bool positional = false;  // exactly one of positional/rotational is true
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  int line = 0;
};

// Parses the text. Throws DataError "<source>:<line>:<column>: <what>, naming the culprit" for a
// line with the wrong number of fields, a non-numeric or non-finite limit, min > max, flags that
// are not exactly one true and one false, a bone listed twice, or no bone at all.
std::vector<LegacyBone> parse_legacy_mapping(const std::string& text, const std::string& source);

struct LegacyImport {
  OrderedJson mapping;
  std::vector<std::string> warnings;  // "<source>:<line>: bone \"X\": ..."
};

// Converts parsed bones into a mapping:
//  - a rotational bone whose mirror (L<->R swapped name) is positional, with non-zero limits:
//    imported as positional with its limits (warning);
//  - a rotational bone with all-zero limits (the thesis' jaw): one rotation channel about "x"
//    driven by "-y" with min_deg = max_deg = 0 (warning: set its angle limits);
//  - any other rotational bone: the same channel; its position limits are dropped (warning);
//  - locked axes (min == max) of a positional bone: a warning per bone and axis.
// `method` is the mapping's default method ("rom_thesis" reproduces the thesis).
LegacyImport import_legacy_mapping(const std::vector<LegacyBone>& bones, const std::string& source,
                                   const std::string& method);

// The L<->R mirror names of a bone name, most likely first: "RInnerEyebrow" -> "LInnerEyebrow",
// "oris03.L" -> "oris03.R", "brow_l" -> "brow_r", "LeftCheek" -> "RightCheek".
std::vector<std::string> mirror_names(const std::string& name);

}  // namespace romface::pipeline
