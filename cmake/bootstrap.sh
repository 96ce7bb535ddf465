#!/bin/sh
# romface set-up on a fresh Debian 12 machine (run as root): installs the missing Debian packages,
# configures, builds and then runs the demo or the whole test suite.
#   sh cmake/bootstrap.sh demo   # the demo on the bundled sample data
#   sh cmake/bootstrap.sh test   # every test (CTest)
# Environment: ROMFACE_BUILD_DIR (default: build), ROMFACE_JOBS (default: nproc).
# ROMFACE_CI_SANITIZE=1 (test mode): then also the sanitizer suite, every target built with
# -DROMFACE_SANITIZE=address,undefined into ROMFACE_SANITIZE_BUILD_DIR (default: build-sanitize),
# and the whole CTest suite run there.
set -eu
mode="${1:-}"
case "$mode" in
  demo|test|build) ;;
  *) echo "usage: sh cmake/bootstrap.sh demo|test|build" >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
root="$(pwd)"
build="${ROMFACE_BUILD_DIR:-build}"
jobs="${ROMFACE_JOBS:-$(nproc 2>/dev/null || echo 2)}"

packages="build-essential cmake pkg-config git ca-certificates
  libglm-dev nlohmann-json3-dev libtinygltf-dev catch2 libcli11-dev libfast-float-dev libstb-dev
  libbenchmark-dev libglfw3-dev libgl1-mesa-dev libgl1-mesa-dri libegl-mesa0 libepoxy-dev
  libimgui-dev xvfb xauth"
# The tests' format check runs clang-format-14 over the product code, the function-length check
# Universal Ctags.
if [ "$mode" = test ]; then packages="$packages clang-format-14 universal-ctags"; fi
# The Python module (editor_tools/python) and its tests: pybind11 and NumPy, pytest, mypy; the
# Blender add-on's tests run in Debian's Blender (about 35 s to install, 87 MB).
if [ "$mode" = test ]; then
  packages="$packages pybind11-dev python3-dev python3-numpy python3-pytest mypy blender"
fi

missing=""
for p in $packages; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
if [ -n "$missing" ]; then
  echo "romface: installing Debian packages:$missing"
  if [ "$(id -u)" -ne 0 ]; then
    echo "romface: missing packages and not root; run as root (or: sudo apt-get install$missing)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  # shellcheck disable=SC2086
  apt-get install -y -q --no-install-recommends $missing
fi

# The demo's test checks the MP4 it encodes with ffmpeg, which nothing else needs: installed when
# it can be, else that test checks the demo's hint and says the MP4 was not tested.
if [ "$mode" = test ] && ! command -v ffmpeg >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ]; then
    echo "romface: installing the Debian package ffmpeg (optional: the demo's MP4)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends ffmpeg ||
      echo "romface: ffmpeg could not be installed: the demo's MP4 is not tested" >&2
  else
    echo "romface: ffmpeg is missing and not root: the demo's MP4 is not tested" >&2
  fi
fi

# The tests check baked glTF files with the Khronos glTF Validator (npm package gltf-validator),
# installed into "$build/npm" before CMake configures (the tests find node and the module then).
if [ "$mode" = test ]; then
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    echo "romface: installing Debian packages: nodejs npm"
    if [ "$(id -u)" -ne 0 ]; then
      echo "romface: node/npm missing and not root; run as root (or: sudo apt-get install nodejs npm)" >&2
      exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends nodejs npm
  fi
  if [ ! -d "$build/npm/node_modules/gltf-validator" ]; then
    echo "romface: installing the glTF Validator (npm gltf-validator) into $build/npm"
    mkdir -p "$build/npm"
    npm install --prefix "$build/npm" --no-audit --no-fund gltf-validator
  fi
  # The schema tests compile the JSON Schemas with ajv and check files with them (npm ajv-cli).
  if [ ! -d "$build/npm/node_modules/ajv-cli" ]; then
    echo "romface: installing ajv (npm ajv-cli) into $build/npm"
    mkdir -p "$build/npm"
    npm install --prefix "$build/npm" --no-audit --no-fund ajv-cli@5
  fi
fi

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"

# The sanitizer suite (ROMFACE_CI_SANITIZE=1): a second build with ASan and UBSan, same tests.
# Its npm tools are the first build's (a link to "$build/npm").
sanitize_suite() {
  sanitize_build="${ROMFACE_SANITIZE_BUILD_DIR:-build-sanitize}"
  mkdir -p "$sanitize_build"
  if [ -d "$build/npm" ] && [ ! -e "$sanitize_build/npm" ]; then
    ln -s "$(cd "$build/npm" && pwd)" "$sanitize_build/npm"
  fi
  start=$(date +%s)
  cmake -S . -B "$sanitize_build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DROMFACE_SANITIZE=address,undefined
  cmake --build "$sanitize_build" -j "$jobs"
  built=$(date +%s)
  ctest --test-dir "$sanitize_build" --output-on-failure -j "$jobs"
  echo "romface: sanitizer suite (address,undefined) in $sanitize_build: build $((built - start)) s," \
       "tests $(($(date +%s) - built)) s"
}

case "$mode" in
  test)
    ctest --test-dir "$build" --output-on-failure -j "$jobs"
    if [ "${ROMFACE_CI_SANITIZE:-0}" = 1 ]; then sanitize_suite; fi
    ;;
  demo)
    sh "$root/samples/demo.sh" "$build"
    ;;
esac
