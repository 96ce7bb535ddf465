// Validating JSON access for the loaders: a SAX-built document (so syntax errors, overflowing
// numbers and duplicate keys are reported with their place), and typed field readers that name
// the JSON path of whatever is wrong.
#include "json_reader.h"

#include "json_document.h"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace romface {

std::string string_printf(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

romface_result fail_quietly(romface_error* error, romface_result code, const char* source,
                            const char* what) noexcept {
  if (!error) return code;
  error->code = code;
  error->line = 0;
  error->column = 0;
  error->path[0] = '\0';
  std::snprintf(error->message, sizeof error->message, "%s: %s", source ? source : "", what);
  return code;
}

// ---- reporting ----------------------------------------------------------------------------------

Reporter Reporter::stop_at_first(romface_error* error, std::string source) {
  Reporter r;
  r.stop_ = true;
  r.error_ = error;
  r.source_ = std::move(source);
  r.state_ = std::make_shared<State>();
  return r;
}

Reporter Reporter::collect(romface_problem_fn fn, void* user, std::string source) {
  Reporter r;
  r.stop_ = false;
  r.fn_ = fn;
  r.user_ = user;
  r.source_ = std::move(source);
  r.state_ = std::make_shared<State>();
  return r;
}

Reporter Reporter::for_source(std::string source) const {
  Reporter r = *this;
  r.source_ = std::move(source);
  return r;
}

void Reporter::fail(romface_result code, const std::string& path, const std::string& what, int line,
                    int column) const {
  if (state_->count++ == 0) state_->first = code;
  if (stop_) {
    romface::fail(error_, code, source_, path, line, column, "%s", what.c_str());
    throw LoadFailure{code};
  }
  // The full message exactly as a loader's romface_error would carry it.
  romface_error composed;
  romface::fail(&composed, code, source_, path, line, column, "%s", what.c_str());
  romface_problem problem{};
  problem.code = code;
  problem.severity = ROMFACE_SEVERITY_ERROR;
  problem.source = source_.c_str();
  problem.path = path.c_str();
  problem.message = what.c_str();
  problem.full_message = composed.message;
  problem.line = line;
  problem.column = column;
  if (fn_ && fn_(user_, &problem) == 0) throw LoadFailure{code};
  throw SkipElement{};
}

// ---- parsing ------------------------------------------------------------------------------------

Json Reader::parse(const char* data, size_t size) const {
  Json document;
  // nlohmann's DOM, but with the path of the value being read, nesting limited to
  // json_text::kMaxDepth levels and duplicate keys refused (or, while collecting, recorded: each
  // is reported and the later value wins).
  using Builder = json_text::PathTrackingBuilder<Json>;
  Builder builder(
      document, reporter_.collecting() ? Builder::Duplicates::record : Builder::Duplicates::refuse);
  const json_text::ParseOutcome outcome = json_text::parse_document(data, size, builder);
  using Problem = json_text::ParseProblem;
  if (outcome.problem == Problem::none) {
    if (reporter_.collecting())
      for (const Builder::Duplicate& d : builder.duplicates())
        element([&] {
          fail(ROMFACE_ERROR_DUPLICATE_NAME, field_path(d.object_path, d.key),
               json_text::duplicate_key_text(d.key));
        });
    return document;
  }
  const romface_result code = outcome.problem == Problem::duplicate_key
                                  ? ROMFACE_ERROR_DUPLICATE_NAME
                              : outcome.problem == Problem::number_overflow
                                  ? ROMFACE_ERROR_NOT_FINITE
                                  : ROMFACE_ERROR_JSON_SYNTAX;  // syntax, too deep
  fail(code, outcome.path, outcome.what, outcome.line, outcome.column);
}

// ---- typed access -------------------------------------------------------------------------------

void Reader::check_header(const Json& document, const char* expected_format) const {
  if (!document.is_object())
    fail(ROMFACE_ERROR_WRONG_TYPE, std::string(),
         "expected a JSON object at the top level, found " + describe(document));
  const Json* format = optional(document, "format");
  if (!format)
    fail(
        ROMFACE_ERROR_MISSING_FIELD, "format",
        "required field \"format\" is missing (expected \"" + std::string(expected_format) + "\")");
  const std::string found = string(*format, "format");
  if (found != expected_format)
    fail(ROMFACE_ERROR_WRONG_FORMAT, "format",
         "format is " + in_quotes(found) + ", expected " + in_quotes(expected_format));
  const Json& version = required(document, std::string(), "version");
  if (!version.is_number())
    fail(ROMFACE_ERROR_WRONG_TYPE, "version", "expected a number, found " + describe(version));
  const double v = version.get<double>();
  if (v != 1.0)
    fail(ROMFACE_ERROR_UNSUPPORTED_VERSION, "version",
         "version " + number_text(v) + " is not supported (this library reads version 1)");
  element([&] {  // an editor's schema association: any string, ignored
    if (const Json* schema = optional(document, kSchemaKey)) string(*schema, kSchemaKey);
  });
}

void Reader::check_keys(const Json& object, const std::string& path,
                        std::initializer_list<const char*> allowed) const {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();
    if (!key.empty() && key[0] == '_') continue;
    if (key == "extras") {
      if (!it.value().is_object())
        element([&] {
          fail(ROMFACE_ERROR_WRONG_TYPE, field_path(path, "extras"),
               "expected an object, found " + describe(it.value()));
        });
      continue;
    }
    bool known = false;
    for (const char* name : allowed) known = known || key == name;
    if (known) continue;
    std::vector<std::string> candidates(allowed.begin(), allowed.end());
    std::string list;
    for (const char* name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
    element([&] {
      fail(ROMFACE_ERROR_INVALID_VALUE, field_path(path, key.c_str()),
           "unknown key " + in_quotes(key) + did_you_mean(key, candidates) +
               " (allowed here: " + list + ", extras, _comments)");
    });
  }
}

const Json& Reader::required(const Json& object, const std::string& object_path,
                             const char* key) const {
  auto it = object.find(key);
  if (it == object.end())
    fail(ROMFACE_ERROR_MISSING_FIELD, field_path(object_path, key),
         "required field " + in_quotes(key) + " is missing");
  return *it;
}

const Json* Reader::optional(const Json& object, const char* key, bool null_is_absent) {
  auto it = object.find(key);
  if (it == object.end()) return nullptr;
  if (null_is_absent && it->is_null()) return nullptr;
  return &*it;
}

const Json& Reader::object(const Json& value, const std::string& path) const {
  if (!value.is_object())
    fail(ROMFACE_ERROR_WRONG_TYPE, path, "expected an object, found " + describe(value));
  return value;
}

const Json& Reader::array(const Json& value, const std::string& path) const {
  if (!value.is_array())
    fail(ROMFACE_ERROR_WRONG_TYPE, path, "expected an array, found " + describe(value));
  return value;
}

const Json& Reader::array(const Json& value, const std::string& path, size_t min_count) const {
  array(value, path);
  if (value.size() < min_count)
    fail(ROMFACE_ERROR_INVALID_VALUE, path,
         "needs at least " + std::to_string(min_count) + (min_count == 1 ? " entry" : " entries") +
             ", found " + std::to_string(value.size()));
  return value;
}

std::string Reader::string(const Json& value, const std::string& path) const {
  if (!value.is_string())
    fail(ROMFACE_ERROR_WRONG_TYPE, path, "expected a string, found " + describe(value));
  return value.get<std::string>();
}

std::string Reader::name(const Json& value, const std::string& path, const char* what) const {
  std::string text = string(value, path);
  if (text.empty()) fail(ROMFACE_ERROR_INVALID_VALUE, path, std::string(what) + " is empty");
  if (text.find('\0') != std::string::npos)
    fail(ROMFACE_ERROR_INVALID_VALUE, path,
         std::string(what) + " " + in_quotes(text.c_str()) + " contains a NUL character");
  return text;
}

double Reader::number(const Json& value, const std::string& path) const {
  if (!value.is_number())
    fail(ROMFACE_ERROR_WRONG_TYPE, path, "expected a number, found " + describe(value));
  const double v = value.get<double>();
  if (!std::isfinite(v))
    fail(ROMFACE_ERROR_NOT_FINITE, path, "value " + number_text(v) + " is not finite");
  return v;
}

float Reader::number_float(const Json& value, const std::string& path) const {
  const double v = number(value, path);
  if (std::fabs(v) > double(FLT_MAX))
    fail(ROMFACE_ERROR_NOT_FINITE, path,
         "value " + number_text(v) + " is not finite as a 32-bit float (it overflows)");
  return static_cast<float>(v);
}

void Reader::expect_vec3(const Json& value, const std::string& path) const {
  if (!value.is_array() || value.size() != 3)
    fail(ROMFACE_ERROR_WRONG_TYPE, path,
         "expected an array of 3 numbers, found " + describe(value));
}

void Reader::vec3(const Json& value, const std::string& path, float out[3]) const {
  expect_vec3(value, path);
  for (size_t a = 0; a < 3; ++a) out[a] = number_float(value[a], index_path(path, a));
}

void Reader::vec3(const Json& value, const std::string& path, double out[3]) const {
  expect_vec3(value, path);
  for (size_t a = 0; a < 3; ++a) out[a] = number(value[a], index_path(path, a));
}

size_t Reader::choice(const Json& value, const std::string& path, const char* what,
                      const std::vector<std::string>& options) const {
  const std::string text = string(value, path);
  for (size_t i = 0; i < options.size(); ++i)
    if (text == options[i]) return i;
  std::string list;
  for (const std::string& option : options) list += (list.empty() ? "" : ", ") + option;
  fail(ROMFACE_ERROR_INVALID_VALUE, path,
       std::string(what) + " " + in_quotes(text) + " is not one of " + list +
           did_you_mean(text, options));
}

}  // namespace romface
