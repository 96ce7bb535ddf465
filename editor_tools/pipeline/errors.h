// The errors and exit codes of the offline pipeline and the `romface` commands built on it: a
// stage throws DataError (bad input, failed check) or UsageError (conflicting options found
// after parsing); the CLI's main prints "romface <cmd>: <message>" and exits with the code.
#pragma once

#include <string>

namespace romface::pipeline {

// Exit codes of every subcommand.
enum ExitCode : int {
  kExitOk = 0,     // success
  kExitData = 1,   // a data error: bad input file, failed check (message names file and culprit)
  kExitUsage = 2,  // a usage error: unknown flag, missing argument, bad flag value
};

// Thrown for a data error; main prints "romface <cmd>: <what>" to stderr and exits 1.
struct DataError {
  std::string message;
};

// Thrown for a usage error detected after parsing (e.g. conflicting flags); exits 2.
struct UsageError {
  std::string message;
};

}  // namespace romface::pipeline
