#!/usr/bin/env bash
# Whole-process timings and peak memory of `romface clean` + `romface profile` on a thesis-sized
# take (5747 frames x 37 FaceRobot markers, 120 Hz, mm: head motion, expressions, a rotating jaw,
# noise, a few gaps), side by side in one run with the numpy/scipy peer
# (../shared/peers/python_pipeline.py, run with /usr/bin/python3 as its README says), and peak
# RSS on a 10x longer take (57,470 frames, ~64 MB of text) against its float data.
#
#   bench/bench_tools.sh [BUILD_DIR]       (default: build; a Release build with bench_clean)
#
# Needs: /usr/bin/time (apt-get install -y time); the peer needs python3-numpy python3-scipy
# python3-pandas. Times are medians of whole-process runs measured by bench_exec (posix_spawn, no
# shell). Machines are shared and noisy: compare the ratio, not the absolute times.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="${1:-$root/build}"
romface="$build/editor_tools/cli/romface"
generate="$build/bench/bench_clean"
exec="$build/bench/bench_exec"
peer="$root/../shared/peers/python_pipeline.py"
python=/usr/bin/python3
runs="${RUNS:-15}"

for tool in "$romface" "$generate" "$exec"; do
  [ -x "$tool" ] || { echo "missing $tool: build $build in Release first" >&2; exit 2; }
done
[ -x /usr/bin/time ] || { echo "missing /usr/bin/time: apt-get install -y time" >&2; exit 2; }

work="$(mktemp -d "${TMPDIR:-/tmp}/romface_bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT
"$generate" generate --frames 5747 --out "$work/take.trc"
"$generate" generate --frames 57470 --out "$work/take10.trc"
# bake: the bundled AnimFace jaw take (41 markers, 60 Hz) looped to the thesis' 5747 frames,
# with the bundled profile and 19-bone mapping onto the MakeHuman head.
data="$root/samples/data"
"$generate" loop "$data/animface/AnimFace_JawMoCap.trc" --frames 5747 --out "$work/jaw5747.trc"
bake_cmd="$romface bake $work/jaw5747.trc --profile $data/animface.profile.json --mapping $data/animface-makehuman.mapping.json --model $data/makehuman/makehuman_head_default_rig.glb -o $work/jaw5747.glb"

flags="--max-gap 10 --cutoff 10 --order 4 --stable-preset facerobot --jaw-preset facerobot --rest-range 0:9"
clean_cmd="$romface clean $work/take.trc -o $work/clean.trc $flags"
profile_cmd="$romface profile $work/take.trc -o $work/profile.json $flags --range percentile:0.5 -q"
both_out_cmd="$profile_cmd --clean-out $work/cleaned"
mkdir -p "$work/cleaned"
peer_cmd="$python $peer process $work/take.trc"

have_peer=1
"$python" -c "import numpy, scipy, pandas" 2>/dev/null || have_peer=0

# Median wall time (ms) of `runs` whole-process runs after 2 warm-ups, measured by bench_exec
# (posix_spawn, no shell in the measurement). Arguments: the run count, then the command(s),
# sequences separated by --then.
median_ms() {
  local n="$1"
  shift
  "$exec" --runs "$n" --warmup 2 -- "$@" | cut -d' ' -f1
}

# Peak RSS (MB) of a command.
peak_mb() {
  /usr/bin/time -f "%M" -o "$work/rss" bash -c "exec $1" >/dev/null 2>&1
  awk '{printf "%.1f\n", $1/1024}' "$work/rss"
}

# shellcheck disable=SC2086  # the commands are word lists on purpose
{
  true_ms=$(median_ms "$runs" /bin/true)
  version_ms=$(median_ms "$runs" $romface version)
  clean_ms=$(median_ms "$runs" $clean_cmd)
  profile_ms=$(median_ms "$runs" $profile_cmd)
  profile1_ms=$(median_ms "$runs" $profile_cmd --threads 1)
  both_out_ms=$(median_ms "$runs" $both_out_cmd)
  both_ms=$(median_ms "$runs" $clean_cmd --then $profile_cmd)
  bake_ms=$(median_ms "$runs" $bake_cmd)
  bake1_ms=$(median_ms "$runs" $bake_cmd --threads 1)
}
peer_ms="n/a"
ratio="n/a"
if [ "$have_peer" = 1 ]; then
  # shellcheck disable=SC2086
  peer_ms=$(median_ms 5 $peer_cmd)
  ratio=$(awk -v a="$peer_ms" -v b="$profile_ms" 'BEGIN {printf "%.1fx", a/b}')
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
echo "5747 frames x 37 markers ($(awk -v b="$(stat -c %s "$work/take.trc")" 'BEGIN {printf "%.1f", b/1048576}') MB of text), median of $runs whole-process runs (bench_exec, no shell):"
printf '  %-58s %10s\n' "command" "wall ms"
printf '  %-58s %10s\n' "/bin/true (what starting any process costs here)" "$true_ms"
printf '  %-58s %10s\n' "romface version (process start only)" "$version_ms"
printf '  %-58s %10s\n' "romface profile, cleaning flags: clean + profile, one pass" "$profile_ms"
printf '  %-58s %10s\n' "  the same on one thread (--threads 1)" "$profile1_ms"
printf '  %-58s %10s\n' "  the same writing the cleaned TRC too (--clean-out)" "$both_out_ms"
printf '  %-58s %10s\n' "romface clean (writes the cleaned TRC)" "$clean_ms"
printf '  %-58s %10s\n' "romface clean, then romface profile (two processes)" "$both_ms"
printf '  %-58s %10s\n' "romface bake, 5747 x 41 AnimFace frames, 19 bones (100 ms)" "$bake_ms"
printf '  %-58s %10s\n' "  the same on one thread (--threads 1)" "$bake1_ms"
printf '  %-58s %10s\n' "python peer: process (one pass, 5 runs)" "$peer_ms"
printf '  %-58s %10s\n' "peer / romface profile (one pass each)" "$ratio"
echo
echo "Peak RSS, 57,470 frames ($text_mb MB of text; float data $float_mb MB, budget 4x = $(awk -v f="$float_mb" 'BEGIN {printf "%.1f", 4*f}') MB):"
printf '  %-58s %10s\n' "command" "peak MB"
printf '  %-58s %10s\n' "romface inspect" "$rss_inspect"
printf '  %-58s %10s\n' "romface clean" "$rss_clean"
printf '  %-58s %10s\n' "romface profile" "$rss_profile"
printf '  %-58s %10s\n' "python peer (5747 frames)" "$rss_peer"
printf '  %-58s %10s\n' "python peer (57,470 frames)" "$rss_peer10"
