// Shared by the `mapping` subcommands: reading files, writing mapping JSON the way people write
// it (short number arrays on one line, keys in their original order), number text and "did you
// mean" suggestions in the runtime's style.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace romface::pipeline {

using OrderedJson = nlohmann::ordered_json;

// The whole file; throws DataError "<path>: cannot read: <reason>".
std::string read_input_file(const std::string& path);

// Pretty JSON with two-space indents, arrays of scalars on one line, and a final newline.
std::string dump_mapping_json(const OrderedJson& value);

// The shortest decimal text that reads back as the same float ("0.03").
std::string float_text(double value);
// `value` rounded to the nearest float, as the double its shortest text reads back as: written to
// JSON it prints as that short text.
double round_to_float(double value);

// " (did you mean \"X\"?)" or "": the runtime's rule (case-insensitive optimal string alignment
// distance, swaps of neighbouring letters count 1, at most a third of the name's length away).
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

// `text` as a message may show it: control characters (C1 too), bytes that are not UTF-8, the
// bidirectional marks and overrides, '"' and '\\' as \xNN (each byte); cut after `limit` characters
// with "...". printable_text("LB\xffrow") is "LB\\xffrow".
std::string printable_text(const std::string& text, std::size_t limit = 64);

// "\"text\"", the text printable_text'ed: every culprit a message quotes (file contents included).
std::string in_quotes(const std::string& text);

// The offset of the first byte of `text` that printable_text would escape for being a control
// character, not UTF-8 or a bidirectional mark, or npos: a name must be UTF-8 text (JSON's
// strings are) to be written and quoted as it is.
std::size_t first_non_text_byte(const std::string& text);

}  // namespace romface::pipeline
