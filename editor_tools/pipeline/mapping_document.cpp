#include "mapping_document.h"

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <utility>

#include <nlohmann/json.hpp>

#include "errors.h"
#include "json_input.h"

namespace romface::pipeline {
namespace {

// Where each value of a (valid) JSON text lies: [begin, end) byte offsets.
struct Node {
  size_t begin = 0, end = 0;
  char kind = 0;                   // '{' object, '[' array, else a scalar
  std::vector<Node> children;      // object member values, or array items, in order
  std::vector<std::string> keys;   // objects: children[i]'s key ...
  std::vector<size_t> key_begins;  // ... and where its quoted key starts
};

class Scanner {
 public:
  explicit Scanner(const std::string& text) : text_(text) {}
  Node document() {
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0)
      at_ = 3;  // a UTF-8 byte order mark, as JSON parsers skip
    skip_space();
    Node root = value(0);
    return root;
  }

 private:
  void skip_space() {
    while (at_ < text_.size() &&
           (text_[at_] == ' ' || text_[at_] == '\t' || text_[at_] == '\n' || text_[at_] == '\r'))
      ++at_;
  }
  // The text was parsed as JSON already: a string ends at its first unescaped quote.
  size_t string_end(size_t from) const {
    size_t i = from + 1;
    while (i < text_.size() && text_[i] != '"') i += text_[i] == '\\' ? 2 : 1;
    return i + 1;
  }
  Node value(int depth) {
    if (depth > 1000) throw DataError{"the mapping nests deeper than 1000 levels"};
    Node node;
    node.begin = at_;
    node.kind = text_[at_];
    if (node.kind == '{') {
      ++at_;
      skip_space();
      while (at_ < text_.size() && text_[at_] != '}') {
        node.key_begins.push_back(at_);
        const size_t key_end = string_end(at_);
        node.keys.push_back(
            nlohmann::json::parse(text_.substr(at_, key_end - at_)).get<std::string>());
        at_ = key_end;
        skip_space();
        ++at_;  // ':'
        skip_space();
        node.children.push_back(value(depth + 1));
        skip_space();
        if (at_ < text_.size() && text_[at_] == ',') ++at_;
        skip_space();
      }
      ++at_;
    } else if (node.kind == '[') {
      ++at_;
      skip_space();
      while (at_ < text_.size() && text_[at_] != ']') {
        node.children.push_back(value(depth + 1));
        skip_space();
        if (at_ < text_.size() && text_[at_] == ',') ++at_;
        skip_space();
      }
      ++at_;
    } else if (node.kind == '"') {
      at_ = string_end(at_);
    } else {
      while (at_ < text_.size() && text_[at_] != ',' && text_[at_] != '}' && text_[at_] != ']' &&
             text_[at_] != ' ' && text_[at_] != '\n' && text_[at_] != '\r' && text_[at_] != '\t')
        ++at_;
    }
    node.end = at_;
    return node;
  }

  const std::string& text_;
  size_t at_ = 0;
};

std::vector<std::string> pointer_tokens(const std::string& pointer) {
  std::vector<std::string> tokens;
  if (pointer.empty()) return tokens;
  if (pointer[0] != '/') throw DataError{"\"" + pointer + "\" is not a JSON pointer"};
  size_t at = 1;
  while (true) {
    const size_t slash = pointer.find('/', at);
    std::string token =
        pointer.substr(at, slash == std::string::npos ? std::string::npos : slash - at);
    for (size_t i = 0; (i = token.find('~', i)) != std::string::npos; ++i)
      token.replace(i, 2, i + 1 < token.size() && token[i + 1] == '1' ? "/" : "~");
    tokens.push_back(token);
    if (slash == std::string::npos) break;
    at = slash + 1;
  }
  return tokens;
}

// The node at `tokens` below `root`, or nullptr.
const Node* find(const Node& root, const std::vector<std::string>& tokens, size_t count) {
  const Node* node = &root;
  for (size_t t = 0; t < count; ++t) {
    const std::string& token = tokens[t];
    if (node->kind == '{') {
      const Node* next = nullptr;
      for (size_t m = 0; m < node->keys.size(); ++m)
        if (node->keys[m] == token) next = &node->children[m];  // keys are unique (the constructor)
      node = next;
    } else if (node->kind == '[') {
      char* end = nullptr;
      const unsigned long index = std::strtoul(token.c_str(), &end, 10);
      if (token.empty() || *end != '\0' || index >= node->children.size()) return nullptr;
      node = &node->children[index];
    } else {
      return nullptr;
    }
    if (!node) return nullptr;
  }
  return node;
}

// The whitespace that starts the line holding offset `at`.
std::string indent_of_line(const std::string& text, size_t at) {
  const size_t line = text.rfind('\n', at);
  const size_t start = line == std::string::npos ? 0 : line + 1;
  size_t end = start;
  while (end < at && (text[end] == ' ' || text[end] == '\t')) ++end;
  return text.substr(start, end - start);
}

}  // namespace

MappingDocument::MappingDocument(std::string text, std::string source)
    : text_(std::move(text)), source_(std::move(source)) {
  const nlohmann::ordered_json parsed = parse_ordered_json_text_unique_keys(text_, source_);
  if (!parsed.is_object()) throw DataError{source_ + ": the mapping is not a JSON object"};
  saved_ = text_;
}

std::optional<std::string> MappingDocument::value_text(const std::string& pointer) const {
  const std::vector<std::string> tokens = pointer_tokens(pointer);
  const Node root = Scanner(text_).document();
  const Node* node = find(root, tokens, tokens.size());
  if (!node) return std::nullopt;
  return text_.substr(node->begin, node->end - node->begin);
}

std::optional<double> MappingDocument::number(const std::string& pointer) const {
  const std::optional<std::string> text = value_text(pointer);
  if (!text) return std::nullopt;
  const nlohmann::json value = nlohmann::json::parse(*text);
  if (!value.is_number()) return std::nullopt;
  return value.get<double>();
}

std::optional<std::string> MappingDocument::string(const std::string& pointer) const {
  const std::optional<std::string> text = value_text(pointer);
  if (!text) return std::nullopt;
  const nlohmann::json value = nlohmann::json::parse(*text);
  if (!value.is_string()) return std::nullopt;
  return value.get<std::string>();
}

size_t MappingDocument::size(const std::string& pointer) const {
  const std::vector<std::string> tokens = pointer_tokens(pointer);
  const Node root = Scanner(text_).document();
  const Node* node = find(root, tokens, tokens.size());
  if (!node) return 0;
  return node->kind == '{' || node->kind == '[' ? node->children.size() : 0;
}

std::string MappingDocument::number_text(double value) { return nlohmann::json(value).dump(); }

void MappingDocument::apply(const std::string& pointer, const std::optional<std::string>& value,
                            Removal* removal) {
  const std::vector<std::string> tokens = pointer_tokens(pointer);
  if (tokens.empty()) throw DataError{source_ + ": the whole mapping cannot be replaced"};
  const Node root = Scanner(text_).document();
  const Node* parent = find(root, tokens, tokens.size() - 1);
  if (!parent || (parent->kind != '{' && parent->kind != '['))
    throw DataError{source_ + ": " + pointer + ": no object or array holds it"};
  const std::string& key = tokens.back();
  if (parent->kind == '[') {
    const Node* item = find(*parent, {key}, 1);
    if (!item || !value) throw DataError{source_ + ": " + pointer + ": no such array entry"};
    text_.replace(item->begin, item->end - item->begin, *value);
    return;
  }
  const std::vector<Node>& values = parent->children;
  const std::vector<size_t>& key_begins = parent->key_begins;
  size_t index = values.size();
  for (size_t m = 0; m < values.size(); ++m)
    if (parent->keys[m] == key) index = m;
  if (index < values.size()) {
    const Node& member = values[index];
    if (value) {
      text_.replace(member.begin, member.end - member.begin, *value);
      return;
    }
    size_t from = key_begins[0], to = member.end;
    if (index > 0) from = values[index - 1].end;     // ", "key": value" after the member before
    else if (values.size() > 1) to = key_begins[1];  // "key": value, up to the next key
    if (removal) *removal = {index, key_begins[0] - parent->begin, text_.substr(from, to - from)};
    text_.erase(from, to - from);
    return;
  }
  if (!value) return;  // absent already
  const std::string member_text = nlohmann::json(key).dump() + ": " + *value;
  if (values.empty()) {
    text_.insert(parent->begin + 1, member_text);
    return;
  }
  // After the last member, laid out like it: on its own line when the object spans lines.
  const bool lines = text_.find('\n', parent->begin) < key_begins.front();
  const std::string separator = lines ? ",\n" + indent_of_line(text_, key_begins.back()) : ", ";
  text_.insert(values.back().end, separator + member_text);
}

bool MappingDocument::record(const std::string& pointer, const std::optional<std::string>& value,
                             bool merge) {
  const std::optional<std::string> before = value_text(pointer);
  if (before == value) return false;
  if (merge && value && before && !done_.empty() && done_.back().pointer == pointer &&
      done_.back().after) {
    apply(pointer, value);
    done_.back().after = value;
    undone_.clear();
    return true;
  }
  Edit edit{pointer, before, value, {}};
  apply(pointer, value, &edit.removal);
  done_.push_back(std::move(edit));
  undone_.clear();
  return true;
}

void MappingDocument::revert(const Edit& edit) {
  if (edit.after || !edit.before) {
    apply(edit.pointer, edit.before);
    return;
  }
  const std::vector<std::string> tokens = pointer_tokens(edit.pointer);
  const Node root = Scanner(text_).document();
  const Node* parent = find(root, tokens, tokens.size() - 1);
  if (!parent || parent->kind != '{')
    throw DataError{source_ + ": " + edit.pointer + ": no object holds it"};
  const size_t at = edit.removal.index == 0 || parent->children.size() < edit.removal.index
                        ? parent->begin + edit.removal.offset_in_parent
                        : parent->children[edit.removal.index - 1].end;
  text_.insert(at, edit.removal.bytes);
}

bool MappingDocument::set(const std::string& pointer, const std::string& json, bool merge) {
  if (nlohmann::json::parse(json, nullptr, false).is_discarded())
    throw DataError{source_ + ": " + pointer + ": " + json + " is not a JSON value"};
  return record(pointer, json, merge);
}

bool MappingDocument::set_number(const std::string& pointer, double value, bool merge) {
  if (!std::isfinite(value))
    throw DataError{source_ + ": " + pointer + ": " + std::to_string(value) + " is not a number"};
  const std::optional<double> now = number(pointer);
  if (now && *now == value) return false;  // the same number, however it is written
  return record(pointer, number_text(value), merge);
}

bool MappingDocument::set_string(const std::string& pointer, const std::string& value) {
  return record(pointer, nlohmann::json(value).dump());
}

bool MappingDocument::remove(const std::string& pointer) { return record(pointer, std::nullopt); }

bool MappingDocument::undo() {
  if (done_.empty()) return false;
  Edit edit = std::move(done_.back());
  done_.pop_back();
  revert(edit);
  undone_.push_back(std::move(edit));
  return true;
}

bool MappingDocument::redo() {
  if (undone_.empty()) return false;
  Edit edit = std::move(undone_.back());
  undone_.pop_back();
  apply(edit.pointer, edit.after, &edit.removal);
  done_.push_back(std::move(edit));
  return true;
}

bool MappingDocument::under_bone(const Edit& edit, size_t bone) {
  const std::string prefix = "/bones/" + std::to_string(bone) + "/";
  return edit.pointer.compare(0, prefix.size(), prefix) == 0;
}

bool MappingDocument::can_undo_bone(size_t bone) const {
  for (const Edit& edit : done_)
    if (under_bone(edit, bone)) return true;
  return false;
}

bool MappingDocument::can_redo_bone(size_t bone) const {
  for (const Edit& edit : undone_)
    if (under_bone(edit, bone)) return true;
  return false;
}

bool MappingDocument::undo_bone(size_t bone) {
  for (size_t i = done_.size(); i-- > 0;)
    if (under_bone(done_[i], bone)) {
      Edit edit = std::move(done_[i]);
      done_.erase(done_.begin() + static_cast<std::ptrdiff_t>(i));
      revert(edit);
      undone_.push_back(std::move(edit));
      return true;
    }
  return false;
}

bool MappingDocument::redo_bone(size_t bone) {
  for (size_t i = undone_.size(); i-- > 0;)
    if (under_bone(undone_[i], bone)) {
      Edit edit = std::move(undone_[i]);
      undone_.erase(undone_.begin() + static_cast<std::ptrdiff_t>(i));
      apply(edit.pointer, edit.after, &edit.removal);
      done_.push_back(std::move(edit));
      return true;
    }
  return false;
}

}  // namespace romface::pipeline
