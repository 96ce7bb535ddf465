#!/bin/sh
# Every libFuzzer target of tests/fuzz, for SECONDS each (the long fuzz run: not part of the test
# command):
#   sh tests/fuzz/run_all.sh SECONDS [JOBS]
# Installs clang-14 if it is missing (apt-get, as root), configures and builds the fuzz build
# (clang-14, ASan + UBSan, $ROMFACE_FUZZ_BUILD, default build-fuzz) with JOBS compile jobs,
# writes the seeds (make_seeds.sh), then runs the targets one after another (JOBS at a time;
# default 1: the cores are shared), each under `nice -n 19` for SECONDS or until
# $ROMFACE_FUZZ_RUNS executions, and prints a table: target, executions, exec/s, crashes, corpus
# size, and the executions and crashes of every run of the binary as built now (the ledger
# <build>/logs/<target>.ledger, keyed by the binary's SHA-256: rebuilt code starts from 0).
# Corpora grow in <build>/corpus/<target> from one run to the next; a crashing input is
# written to <build>/crashes/<target>/ (crash-*, leak-*, timeout-*, oom-*; slow-unit-* files,
# inputs that took over 30 s, are kept there but not counted) and the log is
# <build>/logs/<target>.log. Reproduce with `<build>/<target> <build>/crashes/<target>/crash-...`.
# Exits 1 when any target crashed. Environment: ROMFACE_FUZZ_TARGETS (a space-separated subset),
# ROMFACE_FUZZ_RUNS, ROMFACE_FUZZ_UNTIL=N (run each target only until its build's total reaches N
# executions: `ROMFACE_FUZZ_UNTIL=10000000 sh tests/fuzz/run_all.sh 3600 2` resumes where the
# last run stopped), ROMFACE_FUZZ_NICE (default 19), ROMFACE_SHARED_DATA (the shared data set for
# the TRC and C3D seeds; default ../shared/data).
set -eu
seconds=${1:?usage: run_all.sh SECONDS [JOBS]}
jobs=${2:-1}
case "$seconds$jobs" in *[!0-9]*) echo "usage: run_all.sh SECONDS [JOBS] (whole numbers)" >&2; exit 2 ;; esac
if [ "$jobs" -lt 1 ]; then echo "usage: run_all.sh SECONDS [JOBS] (JOBS >= 1)" >&2; exit 2; fi
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${ROMFACE_FUZZ_BUILD:-$root/build-fuzz}
case "$build" in /*) ;; *) build=$(pwd)/$build ;; esac
niceness=${ROMFACE_FUZZ_NICE:-19}
all="take json_loaders solve trc c3d natnet stream gltf profile_tools mapping_tools legacy_mapping
  mapping_document"
targets=${ROMFACE_FUZZ_TARGETS:-$all}

if ! command -v clang++-14 >/dev/null 2>&1; then
  echo "run_all.sh: installing Debian package clang-14"
  if [ "$(id -u)" -ne 0 ]; then
    echo "run_all.sh: clang-14 missing and not root (sudo apt-get install clang-14)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends clang-14
fi
launcher=""
if command -v ccache >/dev/null 2>&1; then
  launcher="-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache"
fi
# Two runs at once (say, one per core, each with its own ROMFACE_FUZZ_TARGETS) share the build:
# one of them configures, builds and writes the seeds at a time.
mkdir -p "$build"
(
flock 9
# shellcheck disable=SC2086
cmake -S "$root/tests/fuzz" -B "$build" -DROMFACE_BUILD_FUZZERS=ON -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 \
  $launcher >/dev/null
cmake --build "$build" -j "$jobs" --target fuzz_all
ROMFACE_FUZZ_BUILD=$build sh "$here/make_seeds.sh" "$build/seeds" "${ROMFACE_SHARED_DATA:-$root/../shared/data}"
) 9>"$build/.run_all.lock"

# Per target: dictionary and the largest input.
options_of() {
  case "$1" in
    take) echo "-dict=$here/take.dict -max_len=16384" ;;
    json_loaders | profile_tools | mapping_tools | mapping_document)
      echo "-dict=$here/json.dict -max_len=8192" ;;
    trc) echo "-dict=$here/trc.dict -max_len=16384" ;;
    c3d) echo "-max_len=40000" ;;  # the header and parameters of every seed are in its first 40 kB
    stream) echo "-dict=$here/stream.dict -max_len=8192" ;;
    gltf) echo "-dict=$here/gltf.dict -max_len=16384" ;;
    legacy_mapping) echo "-dict=$here/legacy.dict -max_len=4096" ;;
    *) echo "-max_len=4096" ;;
  esac
}

# Findings in <build>/crashes/TARGET: crashes, leaks, timeouts and out-of-memory inputs (not the
# slow-unit-* inputs libFuzzer also writes there, which only took over -report_slow_units).
count_crashes() {
  find "$build/crashes/$1" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
    -o -name 'oom-*' \) | wc -l
}

# run TARGET: one fuzzing session; its numbers go to <build>/logs/TARGET.row.
run() {
  t=$1
  mkdir -p "$build/corpus/$t" "$build/crashes/$t" "$build/logs" "$build/seeds/$t"
  before=$(count_crashes "$t")
  runs=""
  [ -n "${ROMFACE_FUZZ_RUNS:-}" ] && runs="-runs=$ROMFACE_FUZZ_RUNS"
  sha=$(sha256sum "$build/fuzz_$t" | cut -c1-16)
  touch "$build/logs/$t.ledger"
  if [ -n "${ROMFACE_FUZZ_UNTIL:-}" ]; then  # only the executions the ledger lacks
    left=$(awk -v s="$sha" -v u="$ROMFACE_FUZZ_UNTIL" '$1 == s { n += $2 } END { printf "%d", u - n }' \
      "$build/logs/$t.ledger")
    runs="-runs=$left"
  fi
  scratch=${TMPDIR:-/tmp}
  [ -d /dev/shm ] && [ -w /dev/shm ] && scratch=/dev/shm
  if [ -n "${ROMFACE_FUZZ_UNTIL:-}" ] && [ "$left" -le 0 ]; then
    : >"$build/logs/$t.log"  # reached: nothing to run
  else
  # shellcheck disable=SC2046,SC2086
  (cd "$build" && TMPDIR=$scratch nice -n "$niceness" "./fuzz_$t" $(options_of "$t") $runs \
    -max_total_time="$seconds" -timeout=120 -report_slow_units=30 -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$t/" "corpus/$t" "seeds/$t" >"logs/$t.log" 2>&1) || true
  fi
  log=$build/logs/$t.log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if [ -z "$execs" ]; then  # stopped by a crash: the last status line
    execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
    rate=$(grep -o 'exec/s: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  fi
  crashes=$(($(count_crashes "$t") - before))
  corpus=$(find "$build/corpus/$t" -type f | wc -l)
  # The ledger: one line per run of this target (binary's SHA-256, executions, crashes); the
  # total counts the runs of the binary as built now (any change to the code restarts it).
  [ -s "$log" ] && echo "$sha ${execs:-0} $crashes $(date -u +%Y-%m-%dT%H:%M:%SZ)" >>"$build/logs/$t.ledger"
  total=$(awk -v s="$sha" '$1 == s { n += $2 } END { printf "%d", n }' "$build/logs/$t.ledger")
  total_crashes=$(awk -v s="$sha" '$1 == s { n += $3 } END { printf "%d", n }' "$build/logs/$t.ledger")
  printf '%-20s %12s %8s %8s %8s %14s %8s\n' "fuzz_$t" "${execs:-0}" "${rate:-0}" "$crashes" \
    "$corpus" "$total" "$total_crashes" >"$build/logs/$t.row"
}

running=0
for t in $targets; do
  if [ ! -x "$build/fuzz_$t" ]; then
    echo "run_all.sh: no fuzz_$t in $build (targets: $all)" >&2
    exit 2
  fi
  echo "run_all.sh: fuzz_$t for ${seconds}s${ROMFACE_FUZZ_RUNS:+ or $ROMFACE_FUZZ_RUNS runs}"
  run "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait
    running=0
  fi
done
wait

printf '\n%-20s %12s %8s %8s %8s %14s %8s\n' target executions exec/s crashes corpus \
  "build's total" crashes
status=0
for t in $targets; do
  cat "$build/logs/$t.row"
  crashes=$(awk '{print $4}' "$build/logs/$t.row")
  if [ "$crashes" -ne 0 ]; then status=1; fi
done
if [ "$status" -ne 0 ]; then
  echo "run_all.sh: crashes in $build/crashes (logs in $build/logs)" >&2
fi
exit "$status"
