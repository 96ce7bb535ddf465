#include "json_input.h"

#include "errors.h"
#include "json_document.h"
#include "mapping_json.h"

namespace romface::pipeline {
namespace {

template <typename JsonT>
JsonT parse_or_throw(const std::string& text, const std::string& source) {
  JsonT out;
  std::string error;
  if (!json_text::parse_json(text, source, out, error)) throw DataError{error};
  return out;
}

}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  return parse_or_throw<nlohmann::json>(text, source);
}

nlohmann::ordered_json parse_ordered_json_text(const std::string& text, const std::string& source) {
  return parse_or_throw<nlohmann::ordered_json>(text, source);
}

nlohmann::ordered_json parse_ordered_json_text_unique_keys(const std::string& text,
                                                           const std::string& source) {
  using Builder = json_text::PathTrackingBuilder<nlohmann::ordered_json>;
  nlohmann::ordered_json out;
  Builder builder(out, Builder::Duplicates::refuse);
  const json_text::ParseOutcome outcome =
      json_text::parse_document(text.data(), text.size(), builder);
  if (outcome.problem != json_text::ParseProblem::none)
    throw DataError{json_text::located_message(source, outcome.line, outcome.column, outcome.path,
                                               outcome.what)};
  return out;
}

nlohmann::json read_json_file(const std::string& path) {
  return parse_json_text(read_input_file(path), path);
}

}  // namespace romface::pipeline
