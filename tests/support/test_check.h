// The loaders and the checkers are one walk: a helper that runs a check and requires that its
// first problem is the loader's (same code, path and full message), and that a text the loader
// accepts has no problem at all. Used by every test that loads a mapping or a profile, so each
// invalid file of the tests goes through both.
#pragma once

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "romface/romface.h"

namespace romface_test {

struct Problem {
  romface_result code;
  std::string path, message, full_message;
  int line, column;
};

// Collects every problem (go on after each).
inline int collect_problem(void* user, const romface_problem* p) {
  static_cast<std::vector<Problem>*>(user)->push_back(
      Problem{p->code, p->path, p->message, p->full_message, p->line, p->column});
  return 1;
}

// Stops at the first problem.
inline int first_problem(void* user, const romface_problem* p) {
  collect_problem(user, p);
  return 0;
}

// `run(fn, user)` runs the check. `code`/`error`: what the loader returned for the same text.
template <typename Run>
std::vector<Problem> expect_check_agrees(romface_result code, const romface_error& error,
                                         Run&& run) {
  std::vector<Problem> all;
  const romface_result checked = run(collect_problem, &all);
  INFO("loader: " << (code == ROMFACE_OK ? std::string("ok") : std::string(error.message)));
  CHECK(checked == code);
  if (code == ROMFACE_OK) {
    CHECK(all.empty());
    return all;
  }
  REQUIRE(!all.empty());
  CHECK(all.front().code == code);
  CHECK(all.front().path == std::string(error.path));
  CHECK(all.front().full_message == std::string(error.message));
  CHECK(all.front().line == error.line);
  CHECK(all.front().column == error.column);
  // Stopping at the first problem reports exactly that one.
  std::vector<Problem> first;
  CHECK(run(first_problem, &first) == code);
  REQUIRE(first.size() == 1);
  CHECK(first.front().full_message == all.front().full_message);
  return all;
}

}  // namespace romface_test
