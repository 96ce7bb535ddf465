#!/usr/bin/env bash
# Whole-process timings and peak memory of `romface clean` + `romface profile` on a thesis-sized
# take (5747 frames x 37 FaceRobot markers, 120 Hz, mm: head motion, expressions, a rotating jaw,
# noise, a few gaps), side by side in one run with the numpy/scipy peer
# (../shared/peers/python_pipeline.py, run with /usr/bin/python3 as its README says), and peak
# RSS on a 10x longer take (57,470 frames, ~64 MB of text) against its float data.
# Side by side, interleaved round by round so that load falls on both alike: the peer's whole
# process against `romface profile` with the low-pass (--cutoff 10: adaptive, order 4, what the
# default filtering does) and without a --cutoff, as ratios. Stage rates: the file parse in MB/s
# (the tool's ROMFACE_TIMINGS parse lap, and bench_trc_parse's load_trc from a file) next to
# bench_trc_parse's in-memory rate, and the gap fill + filter in ns per sample (the tool's lap on
# all threads, bench_clean's stages on one).
#
#   bench/bench_tools.sh [BUILD_DIR]       (default: build; a Release build with bench_clean,
#                                           bench_exec and bench_trc_parse)
#   RUNS=15 ROUNDS=5 (the defaults): runs per median, rounds of the interleaved comparison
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
parse_bench="$build/bench/bench_trc_parse"
peer="$root/../shared/peers/python_pipeline.py"
python=/usr/bin/python3
runs="${RUNS:-15}"

for tool in "$romface" "$generate" "$exec" "$parse_bench"; do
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
# The peer against romface profile with the low-pass (--cutoff 10: the adaptive filter, order 4,
# what `profile` does by default once it filters by default) and without a --cutoff, interleaved
# round by round (peer, filtered, unfiltered), so that the machine's load falls on all alike.
profile_nf_cmd="$romface profile $work/take.trc -o $work/profile_nf.json ${flags//--cutoff 10 --order 4 /} --range percentile:0.5 -q"
rounds="${ROUNDS:-5}"
peer_list="" filtered_list="" unfiltered_list=""
for _ in $(seq "$rounds"); do
  # shellcheck disable=SC2086
  {
    [ "$have_peer" = 1 ] && peer_list="$peer_list $("$exec" --runs 1 --warmup 0 -- $peer_cmd | cut -d' ' -f1)"
    filtered_list="$filtered_list $(median_ms 3 $profile_cmd)"
    unfiltered_list="$unfiltered_list $(median_ms 3 $profile_nf_cmd)"
  }
done
median_of() { echo "$@" | tr ' ' '\n' | grep . | sort -g | awk '{v[NR] = $1} END {if (NR % 2) print v[(NR + 1) / 2]; else printf "%.1f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
filtered_ms=$(median_of "$filtered_list")
unfiltered_ms=$(median_of "$unfiltered_list")
peer_ms="n/a" ratio="n/a" ratio_nf="n/a"
if [ "$have_peer" = 1 ]; then
  peer_ms=$(median_of "$peer_list")
  ratio=$(awk -v a="$peer_ms" -v b="$filtered_ms" 'BEGIN {printf "%.1fx", a/b}')
  ratio_nf=$(awk -v a="$peer_ms" -v b="$unfiltered_ms" 'BEGIN {printf "%.1fx", a/b}')
fi

# Stage rates. The tool's own stage laps (ROMFACE_TIMINGS=1, medians of the runs): its parse
# lap (the file read and parsed, with the command line) in MB/s, its gap fill + filter lap in
# ns per sample (frames x markers x 3); next to them the in-process benchmarks: bench_trc_parse
# (in memory and from the file, a new Take each time) and bench_clean's stages (one thread).
take_bytes=$(stat -c %s "$work/take.trc")
samples=$((5747 * 37 * 3))
lap_median() {  # the median of stage $1's lap over $runs runs of the filtered profile command
  local list=""
  for _ in $(seq "$runs"); do
    # shellcheck disable=SC2086
    list="$list $(ROMFACE_TIMINGS=1 $profile_cmd 2>&1 >/dev/null | awk -v s="$1" 'index($0, "timing: " s " ") {print $(NF - 4)}')"
  done
  median_of "$list"
}
parse_lap=$(lap_median parse)
filter_lap=$(lap_median "gap fill + filter")
parse_lap_mbs=$(awk -v b="$take_bytes" -v t="$parse_lap" 'BEGIN {printf "%.0f", b / 1e3 / t}')
filter_lap_ns=$(awk -v s="$samples" -v t="$filter_lap" 'BEGIN {printf "%.1f", t * 1e6 / s}')
bench_rate() {  # MB/s of bench_trc_parse's benchmark $1 (5747 frames, $2 threads)
  "$parse_bench" --benchmark_filter="^$1/frames:5747/threads:$2/" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
    awk -F, '$1 ~ /_median"?$/ {printf "%.0f", $6 / 1e6}'
}
stage_ms() {  # bench_clean's stage $1, median of 5 repetitions, ms
  "$generate" --benchmark_filter="^$1/" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
    awk -F, '$1 ~ /_median"?$/ {printf "%.2f", $3}'
}
mem1=$(bench_rate parse_trc_fresh_take 1)
mem2=$(bench_rate parse_trc_fresh_take 2)
file1=$(bench_rate load_trc_file 1)
file2=$(bench_rate load_trc_file 2)
gap_ms=$(stage_ms stage_gap_fill)
adaptive_ms=$(stage_ms stage_filter)
butter_ms=$(stage_ms stage_filter_butterworth)
per_sample() { awk -v s="$samples" -v t="$1" 'BEGIN {printf "%.1f", t * 1e6 / s}'; }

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
echo
echo "Side by side, interleaved: $rounds rounds of (peer once, each romface profile median of 3):"
printf '  %-58s %10s\n' "python peer: process (one pass)" "$peer_ms"
printf '  %-58s %10s\n' "romface profile --cutoff 10 (adaptive low-pass, order 4)" "$filtered_ms"
printf '  %-58s %10s\n' "romface profile without --cutoff" "$unfiltered_ms"
printf '  %-58s %10s\n' "peer / romface profile --cutoff 10" "$ratio"
printf '  %-58s %10s\n' "peer / romface profile without --cutoff" "$ratio_nf"
echo
echo "Stages ($(awk -v b="$take_bytes" 'BEGIN {printf "%.1f", b / 1e6}') MB, $samples samples):"
printf '  %-58s %10s\n' "romface profile's parse lap (file, all threads): MB/s" "$parse_lap_mbs"
printf '  %-58s %10s\n' "bench_trc_parse in memory, 1 / 2 threads: MB/s" "$mem1 / $mem2"
printf '  %-58s %10s\n' "bench_trc_parse from the file (load_trc), 1 / 2 threads: MB/s" "$file1 / $file2"
printf '  %-58s %10s\n' "romface profile's gap fill + filter lap: ns/sample" "$filter_lap_ns"
printf '  %-58s %10s\n' "bench_clean gap fill alone (1 thread): ns/sample" "$(per_sample "$gap_ms")"
printf '  %-58s %10s\n' "bench_clean adaptive low-pass alone (1 thread): ns/sample" "$(per_sample "$adaptive_ms")"
printf '  %-58s %10s\n' "bench_clean Butterworth low-pass alone (1 thread): ns/sample" "$(per_sample "$butter_ms")"
echo
echo "Peak RSS, 57,470 frames ($text_mb MB of text; float data $float_mb MB, budget 4x = $(awk -v f="$float_mb" 'BEGIN {printf "%.1f", 4*f}') MB):"
printf '  %-58s %10s\n' "command" "peak MB"
printf '  %-58s %10s\n' "romface inspect" "$rss_inspect"
printf '  %-58s %10s\n' "romface clean" "$rss_clean"
printf '  %-58s %10s\n' "romface profile" "$rss_profile"
printf '  %-58s %10s\n' "python peer (5747 frames)" "$rss_peer"
printf '  %-58s %10s\n' "python peer (57,470 frames)" "$rss_peer10"
