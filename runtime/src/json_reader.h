// Typed, validating access to a parsed JSON document, shared by the profile and mapping loaders,
// and the Reporter every rule reports through. Every check reports the exact result code and the
// JSON path of the culprit ("bones[3].limits.min[1]") to the Reporter, which either stops at the
// first problem (the loaders: it fills the romface_error and unwinds with a LoadFailure, which
// guarded() turns back into a result code at the C boundary) or hands every problem to a
// romface_problem_fn and goes on with the next element of the walk (the *_check_* calls).
#pragma once

#include <initializer_list>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_set>
#include <vector>

#include "common.h"
#include "json_text.h"

namespace romface {

using Json = nlohmann::json;

// Internal only: thrown after the error struct has been filled (or the problem callback asked to
// stop); never crosses the C boundary.
struct LoadFailure {
  romface_result code;
};

// Internal only: thrown when a problem was reported and the walk goes on. It abandons the
// innermost Reporter::element (one top-level field, one bone entry, one constraint, ...).
struct SkipElement {};

// Where the rules report. One walk serves the loaders (stop at the first problem, today's
// behaviour) and the checkers (every problem, each abandoning only its element).
class Reporter {
 public:
  // The loaders: the first problem fills `error` (may be NULL) and stops the walk.
  static Reporter stop_at_first(romface_error* error, std::string source);
  // The checkers: every problem goes to `fn` (may be NULL: only counted); the walk goes on while
  // it returns nonzero.
  static Reporter collect(romface_problem_fn fn, void* user, std::string source);
  // The same destination and count, another source name ("skeleton").
  Reporter for_source(std::string source) const;

  const std::string& source() const { return source_; }
  bool collecting() const { return !stop_; }
  // Code of the first problem reported through this reporter or its copies (ROMFACE_OK: none).
  romface_result first() const { return state_->first; }
  size_t count() const { return state_->count; }

  // Reports one problem, then stops the walk (LoadFailure) or abandons the element (SkipElement).
  [[noreturn]] void fail(romface_result code, const std::string& path, const std::string& what,
                         int line = 0, int column = 0) const;
  // Abandons the element without a report: it depends on an element already reported (a contact
  // naming a bone whose entry was refused). Only ever reached while collecting.
  [[noreturn]] void skip() const { throw SkipElement{}; }

  // A checker's whole walk: runs `body` until its end or until the callback asks to stop;
  // returns the code of the first problem (ROMFACE_OK: none).
  template <typename Body>
  romface_result check(Body&& body) const {
    try {
      body();
    } catch (const LoadFailure&) {  // the callback asked to stop
    }
    return first();
  }

  // Runs `body`; a problem inside it abandons it (returns false) and the walk goes on with the
  // next element. When stopping at the first problem, nothing is caught: the walk unwinds.
  template <typename Body>
  bool element(Body&& body) const {
    try {
      body();
      return true;
    } catch (const SkipElement&) {
      return false;
    }
  }

 private:
  struct State {
    romface_result first = ROMFACE_OK;
    size_t count = 0;
  };
  Reporter() = default;

  bool stop_ = true;
  romface_error* error_ = nullptr;
  romface_problem_fn fn_ = nullptr;
  void* user_ = nullptr;
  std::string source_;
  std::shared_ptr<State> state_;
};

// Message text shared with the tools (runtime/shared/json_text.h).
using json_text::describe;
using json_text::field_path;
using json_text::in_quotes;
using json_text::index_path;
using json_text::number_text;

// printf into a std::string.
std::string string_printf(const char* format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

// The top-level key both formats accept and ignore: the JSON Schema an editor checks the file by.
inline constexpr const char* kSchemaKey = "$schema";

class Reader {
 public:
  explicit Reader(const Reporter& reporter) : reporter_(reporter) {}

  const std::string& source() const { return reporter_.source(); }
  const Reporter& reporter() const { return reporter_; }

  // Reports through the reporter (which stops or abandons the element).
  [[noreturn]] void fail(romface_result code, const std::string& path, const std::string& what,
                         int line = 0, int column = 0) const {
    reporter_.fail(code, path, what, line, column);
  }
  [[noreturn]] void skip() const { reporter_.skip(); }
  template <typename Body>
  bool element(Body&& body) const {
    return reporter_.element(std::forward<Body>(body));
  }

  // Parses strict JSON text. Syntax errors, and arrays and objects nested deeper than
  // json_text::kMaxDepth (1000) levels, -> ROMFACE_ERROR_JSON_SYNTAX with line and column;
  // numbers that overflow a double (1e999) -> ROMFACE_ERROR_NOT_FINITE with their path; a key that
  // appears twice in one object -> ROMFACE_ERROR_DUPLICATE_NAME. Linear in the text. While
  // collecting, every duplicate key is reported (the later value wins) and the document is
  // returned; a syntax error ends the walk (there is nothing to walk).
  Json parse(const char* data, size_t size) const;

  // Top level: an object whose "format" is `expected_format` and whose "version" is 1, and
  // whose "$schema" (kSchemaKey: an editor's schema association, ignored), if present, is a
  // string. The top-level key list of each format names kSchemaKey.
  void check_header(const Json& document, const char* expected_format) const;

  // Unknown keys of `object` -> ROMFACE_ERROR_INVALID_VALUE with a suggestion among `allowed`.
  // Keys starting with "_" (comments) are ignored; "extras" is allowed and must be an object.
  // Each key is an element: every unknown key is reported.
  void check_keys(const Json& object, const std::string& path,
                  std::initializer_list<const char*> allowed) const;

  // The member `key` of `object` (at `object_path`); MISSING_FIELD if absent.
  const Json& required(const Json& object, const std::string& object_path, const char* key) const;
  // The member `key` or nullptr if absent. `null_is_absent`: an explicit null counts as absent.
  static const Json* optional(const Json& object, const char* key, bool null_is_absent = false);

  // Type checks (ROMFACE_ERROR_WRONG_TYPE "expected ..., found ...").
  const Json& object(const Json& value, const std::string& path) const;
  const Json& array(const Json& value, const std::string& path) const;
  // An array with at least `min_count` elements (INVALID_VALUE if fewer).
  const Json& array(const Json& value, const std::string& path, size_t min_count) const;
  std::string string(const Json& value, const std::string& path) const;
  // A non-empty string without NUL characters (INVALID_VALUE otherwise).
  std::string name(const Json& value, const std::string& path, const char* what) const;
  // A finite number (NOT_FINITE otherwise).
  double number(const Json& value, const std::string& path) const;
  // A finite number that fits a float.
  float number_float(const Json& value, const std::string& path) const;
  // An array of exactly 3 finite numbers.
  void vec3(const Json& value, const std::string& path, float out[3]) const;
  void vec3(const Json& value, const std::string& path, double out[3]) const;
  // One of `options` (INVALID_VALUE with a suggestion otherwise); returns its index.
  // `what` names the field in the message ("method").
  size_t choice(const Json& value, const std::string& path, const char* what,
                const std::vector<std::string>& options) const;

 private:
  void expect_vec3(const Json& value, const std::string& path) const;

  const Reporter& reporter_;
};

// Fills `error` (may be NULL) without allocating: for failures while handling failures.
romface_result fail_quietly(romface_error* error, romface_result code, const char* source,
                            const char* what) noexcept;

// Runs `body` (which returns romface_result) and turns every escaping exception into a result
// code: LoadFailure -> its code (error already filled), std::bad_alloc -> OUT_OF_MEMORY, anything
// else -> INVALID_VALUE with its text. Nothing is ever thrown across the C boundary.
template <typename Body>
romface_result guarded(romface_error* error, const char* source, Body&& body) noexcept {
  try {
    return body();
  } catch (const LoadFailure& failure) {
    return failure.code;
  } catch (const SkipElement&) {  // a walk's element outside any Reporter::element
    return fail_quietly(error, ROMFACE_ERROR_INVALID_VALUE, source, "unexpected failure");
  } catch (const std::bad_alloc&) {
    return fail_quietly(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "out of memory while loading");
  } catch (const std::exception& e) {
    return fail_quietly(error, ROMFACE_ERROR_INVALID_VALUE, source, e.what());
  } catch (...) {
    return fail_quietly(error, ROMFACE_ERROR_INVALID_VALUE, source, "unexpected failure");
  }
}

}  // namespace romface
