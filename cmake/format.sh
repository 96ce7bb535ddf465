#!/bin/sh
# Formats the product code (runtime/, editor_tools/, samples/viewer/) in place with clang-format-14
# and the repository's .clang-format; the test "format: product code follows .clang-format" checks it.
set -eu
cd "$(dirname "$0")/.."
clang_format="${CLANG_FORMAT:-$(command -v clang-format-14 || command -v clang-format || true)}"
if [ -z "$clang_format" ]; then
  echo "format.sh: clang-format-14 not found (apt-get install clang-format-14)" >&2
  exit 1
fi
find runtime editor_tools samples/viewer -type f \( -name '*.c' -o -name '*.h' -o -name '*.cpp' \) \
  -print | sort | xargs "$clang_format" --style=file -i
