// Numeric options, checked on their text before CLI11 converts it. CLI11 alone saturates a number
// that does not fit (`--max-gap 99999999999999999999` became the largest size_t), reads "010" as
// octal and "0x10" as hex, and takes "inf" and "nan" for reals; these checks take plain decimal
// numbers within the option's range and refuse anything else as a usage error (exit 2) that
// names the option and the value:
//
//   whole_number(sub->add_option("--frames", o.frames, "..."), 1, kMaxFrameCount);
//   real_number(sub->add_option("--rate", o.rate_hz, "..."), 1.0, 100000.0);
//
//   romface stream: --frames: 99999999999999999999 is out of range: expected a whole number
//   from 1 to 2147483647
#pragma once

#include <CLI/CLI.hpp>

namespace romface::cli {

// The largest frame count or 0-based frame index an option takes (2^31 - 1: 207 days at 120 Hz).
constexpr long long kMaxFrameCount = 2147483647;

// The longest duration in seconds an option takes (a day: `record --seconds`, `--timeout`).
constexpr double kMaxSeconds = 86400.0;

// The most fixed decimals a TRC output's positions take (--decimals).
constexpr long long kMaxDecimals = 12;

// `option` takes a whole decimal number from `min` to `max` (digits, a leading '-' for a negative
// one; leading zeros are decimal). Returns `option`.
CLI::Option* whole_number(CLI::Option* option, long long min, long long max);

// `option` takes a finite decimal number from `min` to `max` (above `min` when `above_min`).
// Returns `option`.
CLI::Option* real_number(CLI::Option* option, double min, double max, bool above_min = false);

// A port number option: 0 (any free port) to 65535 when `any_port`, else 1 to 65535.
CLI::Option* port_number(CLI::Option* option, bool any_port);

}  // namespace romface::cli
