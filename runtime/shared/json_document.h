// Parsing JSON text into nlohmann::json with every problem located, shared by the runtime's
// loaders (stop at the first duplicate key) and the editor tools (parse_json below: every JSON
// file they read, a later duplicate key winning as nlohmann's own parser does). A SAX builder
// knows the JSON path of the value being read; nesting deeper than kMaxDepth levels is refused
// with its line and column. Linear in the text: a path is only spelled out for a problem, and
// objects of ordered_json find their keys through a hash index, not by a linear search.
// Header-only and internal: never installed.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "json_text.h"

namespace romface::json_text {

// JsonT: nlohmann::json (the runtime) or nlohmann::ordered_json (the tools keep key order).
template <typename JsonT>
class PathTrackingBuilder final : public nlohmann::json_sax<JsonT> {
 public:
  using Json = JsonT;
  using Base = nlohmann::json_sax<JsonT>;
  using typename Base::binary_t;
  using typename Base::number_float_t;
  using typename Base::number_integer_t;
  using typename Base::number_unsigned_t;
  using typename Base::string_t;
  enum class Duplicates { refuse, record };
  struct Duplicate {
    std::string object_path;  // the object holding the key ("" at the top level)
    std::string key;
  };

  // refuse: parsing stops at a key seen twice in one object; record: the later value wins.
  // Parsing stops at an array or object that opens level max_depth + 1 (too_deep()).
  PathTrackingBuilder(Json& root, Duplicates duplicates, std::size_t max_depth = kMaxDepth)
      : root_(root), policy_(duplicates), max_depth_(max_depth) {}

  bool null() override { return insert(Json(nullptr)); }
  bool boolean(bool value) override { return insert(Json(value)); }
  bool number_integer(number_integer_t value) override { return insert(Json(value)); }
  bool number_unsigned(number_unsigned_t value) override { return insert(Json(value)); }
  bool number_float(number_float_t value, const string_t&) override { return insert(Json(value)); }
  bool string(string_t& value) override { return insert(Json(std::move(value))); }
  bool binary(binary_t&) override { return false; }  // never produced by JSON text

  bool start_object(std::size_t) override { return open(Json::object()); }
  bool key(string_t& key) override {
    Open& top = open_.back();
    if (has_key(top, key)) {
      duplicates_.push_back(Duplicate{path_of(open_.size() - 1), key});
      if (policy_ == Duplicates::refuse) return false;
    }
    top.key = std::move(key);
    return true;
  }
  bool end_object() override {
    open_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_array() override {
    open_.pop_back();
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    error_position_ = position;
    error_id_ = ex.id;
    error_token_ = last_token;
    error_text_ = ex.what();
    error_path_ = next_path();
    return false;
  }

  // Keys seen twice, in the order read (with `refuse`, at most one: where parsing stopped).
  const std::vector<Duplicate>& duplicates() const { return duplicates_; }
  // Parsing stopped at an array or object deeper than max_depth.
  bool too_deep() const { return too_deep_; }
  // The syntax error, if parse_error was called (error_id() != 0): nlohmann's byte count, id,
  // last token, message, and the path of the value being read.
  std::size_t error_position() const { return error_position_; }
  int error_id() const { return error_id_; }
  const std::string& error_token() const { return error_token_; }
  const std::string& error_text() const { return error_text_; }
  const std::string& error_path() const { return error_path_; }

 private:
  using Object = typename Json::object_t;
  // ordered_json's objects are vectors searched linearly: their keys are indexed on the side.
  static constexpr bool kOrdered =
      std::is_base_of_v<std::vector<typename Object::value_type>, Object>;

  struct Open {
    Json* value;
    std::string key;                                    // objects: the key whose value comes next
    std::unordered_map<std::string, std::size_t> slot;  // kOrdered objects: key -> element
  };

  bool has_key(const Open& top, const string_t& key) const {
    if constexpr (kOrdered) return top.slot.count(key) != 0;
    else return top.value->contains(key);
  }

  // The path of open container `level` (0: the root), from the keys and indices above it.
  std::string path_of(std::size_t level) const {
    std::string path;
    for (std::size_t at = 1; at <= level; ++at) {
      const Open& parent = open_[at - 1];
      if (parent.value->is_array()) path = index_path(path, parent.value->size() - 1);
      else if (!parent.key.empty()) path = field_path(path, parent.key);
    }
    return path;
  }

  // Path of the value that would be read next.
  std::string next_path() const {
    if (open_.empty()) return std::string();
    const Open& top = open_.back();
    const std::string path = path_of(open_.size() - 1);
    if (top.value->is_array()) return index_path(path, top.value->size());
    return top.key.empty() ? path : field_path(path, top.key);
  }

  Json* place(Json&& value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Open& top = open_.back();
    if (top.value->is_array()) {
      top.value->push_back(std::move(value));
      return &top.value->back();
    }
    if constexpr (kOrdered) {
      auto& items =
          static_cast<typename Object::Container&>(top.value->template get_ref<Object&>());
      const auto found = top.slot.find(top.key);
      if (found != top.slot.end()) return &(items[found->second].second = std::move(value));
      top.slot.emplace(top.key, items.size());
      items.emplace_back(top.key, std::move(value));
      return &items.back().second;
    } else {
      Json& slot = (*top.value)[top.key];
      slot = std::move(value);
      return &slot;
    }
  }
  bool insert(Json&& value) { return place(std::move(value)) != nullptr; }
  bool open(Json&& container) {
    if (open_.size() >= max_depth_) {
      too_deep_ = true;
      return false;
    }
    Json* value = place(std::move(container));
    open_.push_back(Open{value, std::string(), {}});
    return true;
  }

  Json& root_;
  Duplicates policy_;
  std::size_t max_depth_;
  bool too_deep_ = false;
  std::vector<Open> open_;
  std::vector<Duplicate> duplicates_;
  std::size_t error_position_ = 0;
  int error_id_ = 0;
  std::string error_token_, error_text_, error_path_;
};

// What stopped a parse, located and worded as the runtime's loaders report it.
enum class ParseProblem { none, syntax, number_overflow, duplicate_key, too_deep };
struct ParseOutcome {
  ParseProblem problem = ParseProblem::none;
  std::string path;          // the culprit's JSON path (a duplicate key, an overflowing number)
  std::string what;          // "key \"a\" appears twice in the same object", nlohmann's reason...
  int line = 0, column = 0;  // 1-based; 0 for a duplicate key (its path says where)
};

// "key \"a\" appears twice in the same object".
inline std::string duplicate_key_text(const std::string& key) {
  return "key " + in_quotes(key) + " appears twice in the same object";
}

namespace detail {

// nlohmann's text after its own "[json.exception.parse_error.101] parse error at line 1, column
// 2: "
inline std::string syntax_reason(const std::string& what) {
  const std::size_t prefix = what.find("parse error");
  if (prefix != std::string::npos) {
    const std::size_t colon = what.find(": ", prefix);
    if (colon != std::string::npos) return what.substr(colon + 2);
  }
  const std::size_t bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

// Start of the token that ends at `end` (a string's closing quote, or the last character of a
// number or literal); other tokens are one character long.
inline std::size_t token_start(const char* data, std::size_t end) {
  auto is_literal = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-';
  };
  if (data[end] == '"') {
    for (std::size_t i = end; i-- > 0;) {
      if (data[i] != '"') continue;
      std::size_t backslashes = 0;
      while (backslashes < i && data[i - 1 - backslashes] == '\\') ++backslashes;
      if (backslashes % 2 == 0) return i;
    }
    return end;
  }
  if (!is_literal(data[end])) return end;
  std::size_t start = end;
  while (start > 0 && is_literal(data[start - 1])) --start;
  return start;
}

}  // namespace detail

// Parses strict JSON `data` through `builder` (which fills its root). A syntax error and a number
// overflowing a double come with their line and column, a duplicate key (refused by the builder)
// with its path, nesting deeper than the builder's limit with the line and column of the bracket
// that opens the level too many.
template <typename JsonT>
ParseOutcome parse_document(const char* data, std::size_t size,
                            PathTrackingBuilder<JsonT>& builder) {
  ParseOutcome out;
  if (JsonT::sax_parse(data, data + size, &builder, nlohmann::json::input_format_t::json,
                       /*strict=*/true))
    return out;
  if (builder.too_deep()) {
    const TextLocation at = locate(data, too_deep_offset(data, size));
    return ParseOutcome{ParseProblem::too_deep, std::string(), too_deep_text(), at.line, at.column};
  }
  if (builder.error_id() == 0 && !builder.duplicates().empty()) {  // stopped at a duplicate key
    const auto& duplicate = builder.duplicates().front();
    return ParseOutcome{ParseProblem::duplicate_key,
                        field_path(duplicate.object_path, duplicate.key),
                        duplicate_key_text(duplicate.key), 0, 0};
  }
  // nlohmann reports the count of bytes read, the offending one included: 1-based. A well-formed
  // but unexpected token ("version" where a comma belongs) has been read whole: point at its start.
  std::size_t offset =
      std::min(builder.error_position() > 0 ? builder.error_position() - 1 : 0, size);
  const std::string& text = builder.error_text();
  const bool whole_token =
      builder.error_id() == 406 || (text.find("- unexpected ") != std::string::npos &&
                                    text.find("unexpected end of input") == std::string::npos);
  if (whole_token && offset < size) offset = detail::token_start(data, offset);
  const TextLocation at = locate(data, offset);
  if (builder.error_id() == 406)  // "number overflow": a literal beyond the double range
    return ParseOutcome{
        ParseProblem::number_overflow, builder.error_path(),
        "number " + builder.error_token() + " is not finite (it overflows a double)", at.line,
        at.column};
  return ParseOutcome{ParseProblem::syntax, std::string(), detail::syntax_reason(text), at.line,
                      at.column};
}

// The editor tools' JSON reader: strict JSON `data` into `out` (nlohmann::json or ordered_json),
// a key seen twice keeping its later value (nlohmann's own rule). On failure returns false with
// `error` = "<source>:<line>:<column>: <reason>" (a number overflowing a double also names its
// path), as the runtime's messages read; nesting deeper than kMaxDepth levels is such a failure.
template <typename JsonT>
bool parse_json(const char* data, std::size_t size, const std::string& source, JsonT& out,
                std::string& error) {
  using Builder = PathTrackingBuilder<JsonT>;
  Builder builder(out, Builder::Duplicates::record);
  const ParseOutcome outcome = parse_document(data, size, builder);
  if (outcome.problem == ParseProblem::none) return true;
  error = located_message(source, outcome.line, outcome.column, outcome.path, outcome.what);
  return false;
}
template <typename JsonT>
bool parse_json(const std::string& text, const std::string& source, JsonT& out,
                std::string& error) {
  return parse_json(text.data(), text.size(), source, out, error);
}

}  // namespace romface::json_text
