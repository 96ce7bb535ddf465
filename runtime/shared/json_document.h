// A SAX builder for nlohmann::json that knows the JSON path of the value being read, shared by
// the runtime's loaders (stop at the first duplicate key) and the tools' mapping check (record
// every duplicate key and go on, to list all problems). Header-only and internal: never
// installed.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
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
  PathTrackingBuilder(Json& root, Duplicates duplicates) : root_(root), policy_(duplicates) {}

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
    if (top.value->contains(key)) {
      duplicates_.push_back(Duplicate{top.path, key});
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
  // The syntax error, if parse_error was called (error_id() != 0): nlohmann's byte count, id,
  // last token, message, and the path of the value being read.
  std::size_t error_position() const { return error_position_; }
  int error_id() const { return error_id_; }
  const std::string& error_token() const { return error_token_; }
  const std::string& error_text() const { return error_text_; }
  const std::string& error_path() const { return error_path_; }

 private:
  struct Open {
    Json* value;
    std::string path;
    std::string key;  // objects: the key whose value comes next
  };

  // Path of the value that would be read next.
  std::string next_path() const {
    if (open_.empty()) return std::string();
    const Open& top = open_.back();
    if (top.value->is_array()) return index_path(top.path, top.value->size());
    return top.key.empty() ? top.path : field_path(top.path, top.key);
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
    Json& slot = (*top.value)[top.key];
    slot = std::move(value);
    return &slot;
  }
  bool insert(Json&& value) { return place(std::move(value)) != nullptr; }
  bool open(Json&& container) {
    std::string path = next_path();
    Json* value = place(std::move(container));
    open_.push_back(Open{value, std::move(path), std::string()});
    return true;
  }

  Json& root_;
  Duplicates policy_;
  std::vector<Open> open_;
  std::vector<Duplicate> duplicates_;
  std::size_t error_position_ = 0;
  int error_id_ = 0;
  std::string error_token_, error_text_, error_path_;
};

}  // namespace romface::json_text
