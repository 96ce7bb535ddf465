#!/usr/bin/env bash
# Whole-process timings and peak memory of `romface clean` + `romface profile` on a thesis-sized
# take (5747 frames x 37 FaceRobot markers, 120 Hz, mm: head motion, expressions, a rotating jaw,
# noise, a few gaps), side by side in one run with the numpy/scipy peer
# (../shared/peers/python_pipeline.py, run with /usr/bin/python3 as its README says), and peak
# RSS on a 10x longer take (57,470 frames, ~64 MB of text) against its float data.
#
#   bench/bench_tools.sh [BUILD_DIR]       (default: build; a Release build with bench_clean)
#
# Needs: /usr/bin/time (apt-get install -y time); hyperfine if installed (else repeated runs and
# the median); the peer needs python3-numpy python3-scipy python3-pandas. Machines are shared and
# noisy: compare the ratio, not the absolute times.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="${1:-$root/build}"
romface="$build/editor_tools/cli/romface"
generate="$build/bench/bench_clean"
peer="$root/../shared/peers/python_pipeline.py"
python=/usr/bin/python3
runs="${RUNS:-15}"

for tool in "$romface" "$generate"; do
  [ -x "$tool" ] || { echo "missing $tool: build $build in Release first" >&2; exit 2; }
done
[ -x /usr/bin/time ] || { echo "missing /usr/bin/time: apt-get install -y time" >&2; exit 2; }

work="$(mktemp -d "${TMPDIR:-/tmp}/romface_bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT
"$generate" generate --frames 5747 --out "$work/take.trc"
"$generate" generate --frames 57470 --out "$work/take10.trc"

flags="--max-gap 10 --cutoff 10 --order 4 --stable-preset facerobot --jaw-preset facerobot --rest-range 0:9"
clean_cmd="$romface clean $work/take.trc -o $work/clean.trc $flags"
profile_cmd="$romface profile $work/take.trc -o $work/profile.json $flags --range percentile:0.5 -q"
both_cmd="$clean_cmd >/dev/null && $profile_cmd"
peer_cmd="$python $peer process $work/take.trc"

have_peer=1
"$python" -c "import numpy, scipy, pandas" 2>/dev/null || have_peer=0

# Median wall time (ms) of a shell command, `runs` times after 2 warm-ups.
median_ms() {
  local cmd="$1" n="$2"
  if command -v hyperfine >/dev/null 2>&1; then
    hyperfine --warmup 2 --runs "$n" --export-json "$work/h.json" --style none "$cmd" >/dev/null 2>&1
    "$python" -c "import json,sys; r=json.load(open(sys.argv[1]))['results'][0]; print('%.1f' % (r['median']*1e3))" "$work/h.json" 2>/dev/null ||
      python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['results'][0]; print('%.1f' % (r['median']*1e3))" "$work/h.json"
    return
  fi
  local times=()
  for i in 1 2; do bash -c "$cmd" >/dev/null 2>&1; done
  for ((i = 0; i < n; ++i)); do
    local t0 t1
    t0=$(date +%s%N)
    bash -c "$cmd" >/dev/null 2>&1
    t1=$(date +%s%N)
    times+=($(((t1 - t0) / 1000)))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {m=(NR%2)?a[(NR+1)/2]:(a[NR/2]+a[NR/2+1])/2; printf "%.1f\n", m/1000}'
}

# Peak RSS (MB) of a command.
peak_mb() {
  /usr/bin/time -f "%M" -o "$work/rss" bash -c "exec $1" >/dev/null 2>&1
  awk '{printf "%.1f\n", $1/1024}' "$work/rss"
}

clean_ms=$(median_ms "$clean_cmd" "$runs")
profile_ms=$(median_ms "$profile_cmd" "$runs")
both_ms=$(median_ms "$both_cmd" "$runs")
version_ms=$(median_ms "$romface version" "$runs")
peer_ms="n/a"
ratio="n/a"
if [ "$have_peer" = 1 ]; then
  peer_ms=$(median_ms "$peer_cmd" 5)
  ratio=$(awk -v a="$peer_ms" -v b="$both_ms" 'BEGIN {printf "%.1fx", a/b}')
fi

frames10=57470
float_mb=$(awk -v f=$frames10 'BEGIN {printf "%.1f", f*37*3*4/1048576}')
text_mb=$(awk -v b="$(stat -c %s "$work/take10.trc")" 'BEGIN {printf "%.1f", b/1048576}')
rss_inspect=$(peak_mb "$romface inspect $work/take10.trc")
rss_clean=$(peak_mb "$romface clean $work/take10.trc -o $work/clean10.trc $flags")
rss_profile=$(peak_mb "$romface profile $work/take10.trc -o $work/profile10.json $flags --range percentile:0.5 -q")
rss_peer="n/a"
[ "$have_peer" = 1 ] && rss_peer=$(peak_mb "$peer_cmd")
rss_peer10="n/a"
[ "$have_peer" = 1 ] && rss_peer10=$(peak_mb "$python $peer process $work/take10.trc")

echo
echo "romface clean + profile vs the numpy/scipy peer ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
echo "5747 frames x 37 markers ($(awk -v b="$(stat -c %s "$work/take.trc")" 'BEGIN {printf "%.1f", b/1048576}') MB of text), median of $runs whole-process runs:"
printf '  %-44s %10s\n' "command" "wall ms"
printf '  %-44s %10s\n' "romface version (process start only)" "$version_ms"
printf '  %-44s %10s\n' "romface clean (writes the cleaned TRC)" "$clean_ms"
printf '  %-44s %10s\n' "romface profile (percentile:0.5)" "$profile_ms"
printf '  %-44s %10s\n' "romface clean + profile (budget 40 ms)" "$both_ms"
printf '  %-44s %10s\n' "python peer: process (one pass, 5 runs)" "$peer_ms"
printf '  %-44s %10s\n' "peer / romface clean+profile" "$ratio"
echo
echo "Peak RSS, 57,470 frames ($text_mb MB of text; float data $float_mb MB, budget 4x = $(awk -v f="$float_mb" 'BEGIN {printf "%.1f", 4*f}') MB):"
printf '  %-44s %10s\n' "command" "peak MB"
printf '  %-44s %10s\n' "romface inspect" "$rss_inspect"
printf '  %-44s %10s\n' "romface clean" "$rss_clean"
printf '  %-44s %10s\n' "romface profile" "$rss_profile"
printf '  %-44s %10s\n' "python peer (5747 frames)" "$rss_peer"
printf '  %-44s %10s\n' "python peer (57,470 frames)" "$rss_peer10"
