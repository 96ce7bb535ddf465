#!/bin/sh
# Seed corpora for fuzz_trc and fuzz_c3d (see CMakeLists.txt here):
#   sh tests/fuzz/make_seeds.sh <out-dir> [<shared data dir>]
# <out-dir>/trc: the real TRC files of <shared>/real-marker-files/trc (36 files of other
# people's software), the project's TRC test files (tests/data/trc-variants, tests/data/real-trc)
# and a few small synthetic ones (comma-separated, extra columns, repeated times);
# <out-dir>/c3d: the real C3D files of <shared>/real-marker-files/c3d. The shared directory
# defaults to ../shared/data next to the source tree. Files are copied under plain names
# (some originals have spaces or Cyrillic letters).
set -eu
out=${1:?usage: make_seeds.sh <out-dir> [<shared data dir>]}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
shared=${2:-$root/../shared/data}
real=$shared/real-marker-files
if [ ! -d "$real/trc" ] || [ ! -d "$real/c3d" ]; then
  echo "make_seeds.sh: no real marker files under $real (expected trc/ and c3d/)" >&2
  exit 1
fi
mkdir -p "$out/trc" "$out/c3d"
n=0
for f in "$real"/trc/*.trc "$root"/tests/data/trc-variants/*.trc "$root"/tests/data/real-trc/*.trc; do
  n=$((n + 1))
  cp "$f" "$out/trc/seed$n.trc"
done
printf 'PathFileType,4,(X/Y/Z),c.trc,,\nDataRate,CameraRate,NumFrames,NumMarkers,Units,,\n50,50,2,1,m,,\nFrame#,Time,A,,,\n,,X1,Y1,Z1,\n,,,,,\n1,0,1,2,3\n2,0.02,NaN,,6\n' > "$out/trc/comma.trc"
printf 'PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tNumFrames\tNumMarkers\tUnits\n100\t3\t1\tmm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n\n1\t0\t1\t2\t3\t4\t5\t6\n3\t0.01\t1\t2\t3\n4\t0.01\t1\t\t3\t\t\t\n' > "$out/trc/odd_rows.trc"
m=0
for f in "$real"/c3d/*; do
  m=$((m + 1))
  cp "$f" "$out/c3d/seed$m.c3d"
done
echo "make_seeds.sh: $((n + 2)) TRC seeds in $out/trc, $m C3D seeds in $out/c3d"
