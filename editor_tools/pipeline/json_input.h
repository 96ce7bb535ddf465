// JSON input as every command reads it: the one JSON reader of the tools
// (runtime/shared/json_document.h's json_text::parse_json: strict JSON, arrays and objects nested
// at most 1000 levels, a duplicate key's later value wins), failures thrown as DataError.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace romface::pipeline {

// `text` parsed; `source` names it in the message. Throws DataError
// "<source>:<line>:<column>: <reason>" ("... arrays and objects nested deeper than 1000 levels").
nlohmann::json parse_json_text(const std::string& text, const std::string& source);
nlohmann::ordered_json parse_ordered_json_text(const std::string& text, const std::string& source);
// As parse_ordered_json_text, but a key twice in one object is refused as the runtime's loaders
// refuse it: DataError "<source>: <path>: key \"k\" appears twice in the same object" (the
// mapping document: an edit at a duplicated key would have no one place to go).
nlohmann::ordered_json parse_ordered_json_text_unique_keys(const std::string& text,
                                                           const std::string& source);

// The file at `path` (read_input_file: "<path>: cannot read: <reason>"), parsed as above.
nlohmann::json read_json_file(const std::string& path);

}  // namespace romface::pipeline
