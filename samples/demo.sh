#!/bin/sh
# The demo: the best end-to-end run available. Called by `sh cmake/bootstrap.sh demo`.
set -eu
build="${1:-build}"
echo "romface demo: the runtime is built; the end-to-end demo lands with the runtime's solver."
"$build/tests/header_compiles_as_c99" && echo "romface demo: library linked and called OK"
