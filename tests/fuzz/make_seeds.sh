#!/bin/sh
# Seed corpora for the fuzz targets (see CMakeLists.txt here), one folder per target, named as the
# target without its fuzz_ prefix:
#   sh tests/fuzz/make_seeds.sh <out-dir> [<shared data dir>]
# json_loaders: every JSON file of tests/data and samples/data; profile_tools: the profiles among
# them; mapping_tools and mapping_document: the mappings; legacy_mapping: tests/data/thesis's text
# files; trc: the project's TRC test files (tests/data/trc-variants, tests/data/real-trc), two small
# synthetic ones (comma-separated, extra columns, repeated times) and, when the shared data set is
# there, its real TRC files (<shared>/real-marker-files/trc: 36 files of other people's software);
# c3d: tests/data/real-c3d and the shared real C3D files; take, natnet, stream, gltf: written by the
# seed programs take_seeds, natnet_seeds, stream_seeds and gltf_seeds of the fuzz build
# ($ROMFACE_FUZZ_BUILD, default <source>/build-fuzz; a program not built there is skipped with a
# note). solve has no seeds (its inputs are raw frames). The shared directory defaults to
# ../shared/data next to the source tree. Files are copied under plain names (some originals have
# spaces or Cyrillic letters).
set -eu
out=${1:?usage: make_seeds.sh <out-dir> [<shared data dir>]}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
shared=${2:-$root/../shared/data}
real=$shared/real-marker-files
build=${ROMFACE_FUZZ_BUILD:-$root/build-fuzz}
mkdir -p "$out"
for d in json_loaders profile_tools mapping_tools mapping_document legacy_mapping trc c3d take natnet stream gltf; do
  rm -rf "${out:?}/$d"
  mkdir -p "$out/$d"
done

# copy DIR NAME FILE...: FILE... into $out/DIR as NAME1.EXT, NAME2.EXT, ...
copy() {
  dir=$1 name=$2
  shift 2
  i=$(find "$out/$dir" -type f | wc -l)
  for f in "$@"; do
    [ -f "$f" ] || continue
    i=$((i + 1))
    cp "$f" "$out/$dir/$name$i.${f##*.}"
  done
}

json=$(find "$root/tests/data" "$root/samples/data" "$root/tests/samples/data" -name '*.json' | sort)
# shellcheck disable=SC2086
copy json_loaders seed $json
for f in $json; do
  if grep -q '"romface.profile"' "$f"; then copy profile_tools seed "$f"; fi
  if grep -q '"romface.mapping"' "$f"; then
    copy mapping_tools seed "$f"
    copy mapping_document seed "$f"
  fi
done
copy legacy_mapping seed "$root"/tests/data/thesis/*.txt

copy trc seed "$root"/tests/data/trc-variants/*.trc "$root"/tests/data/real-trc/*.trc
printf 'PathFileType,4,(X/Y/Z),c.trc,,\nDataRate,CameraRate,NumFrames,NumMarkers,Units,,\n50,50,2,1,m,,\nFrame#,Time,A,,,\n,,X1,Y1,Z1,\n,,,,,\n1,0,1,2,3\n2,0.02,NaN,,6\n' > "$out/trc/comma.trc"
printf 'PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tNumFrames\tNumMarkers\tUnits\n100\t3\t1\tmm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n\n1\t0\t1\t2\t3\t4\t5\t6\n3\t0.01\t1\t2\t3\n4\t0.01\t1\t\t3\t\t\t\n' > "$out/trc/odd_rows.trc"
copy c3d seed "$root"/tests/data/real-c3d/*.c3d
if [ -d "$real/trc" ] && [ -d "$real/c3d" ]; then
  copy trc real "$real"/trc/*.trc
  copy c3d real "$real"/c3d/*
else
  echo "make_seeds.sh: no shared real marker files under $real (expected trc/ and c3d/):" \
       "TRC and C3D seeds from tests/data only" >&2
fi

# The seed programs of the fuzz build.
seeds_of() {
  program=$build/$1
  shift
  if [ -x "$program" ]; then
    "$program" "$@"
  else
    echo "make_seeds.sh: $program not built: no seeds in $1" >&2
  fi
}
seeds_of take_seeds "$out/take" "$root"/tests/data/trc-variants/exampleFormat.trc \
  "$root"/tests/data/trc-variants/dataWithEformat.trc \
  "$root"/tests/data/trc-variants/dataWithNaNsOfDifferentCases.trc \
  "$root"/tests/data/real-trc/opynsim_duplicate_time_row.trc
seeds_of natnet_seeds "$out/natnet"
seeds_of stream_seeds "$out/stream"
seeds_of gltf_seeds "$out/gltf"

for d in json_loaders profile_tools mapping_tools mapping_document legacy_mapping trc c3d take natnet stream gltf; do
  printf '%s: %s  ' "$d" "$(find "$out/$d" -type f | wc -l)"
done
echo "(seeds in $out)"
