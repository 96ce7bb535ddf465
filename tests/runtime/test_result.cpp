// Result codes: one list generates the enum and the strings; codes are stable.
#include <catch2/catch.hpp>
#include <cstring>
#include <set>
#include <string>

#include "romface/romface.h"

TEST_CASE("every result code has its own non-empty string", "[result]") {
  std::set<std::string> seen;
  for (int code = 0; code < ROMFACE_RESULT_COUNT_; ++code) {
    const char* text = romface_result_string(static_cast<romface_result>(code));
    REQUIRE(text != nullptr);
    REQUIRE(std::strlen(text) > 0);
    REQUIRE(seen.insert(text).second);
  }
  CHECK(std::string(romface_result_string(ROMFACE_OK)) == "ok");
  CHECK(std::string(romface_result_string(ROMFACE_ERROR_UNKNOWN_MARKER)) == "unknown marker");
  CHECK(std::string(romface_result_string(static_cast<romface_result>(ROMFACE_RESULT_COUNT_))) ==
        "unknown result code");
}

TEST_CASE("result codes keep their published values", "[result]") {
  CHECK(ROMFACE_OK == 0);
  CHECK(ROMFACE_ERROR_INVALID_ARGUMENT == 1);
  CHECK(ROMFACE_ERROR_UNKNOWN_MARKER == 13);
  CHECK(ROMFACE_ERROR_DEGENERATE == 22);
}

TEST_CASE("version matches the header", "[result]") {
  CHECK(romface_version() == ((ROMFACE_VERSION_MAJOR << 16) | (ROMFACE_VERSION_MINOR << 8) |
                              ROMFACE_VERSION_PATCH));
}
