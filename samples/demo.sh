#!/bin/sh
# The demo: the MakeHuman head performing the four bundled AnimFace takes (jaw, brows, cheeks,
# nose), retargeted by the runtime twice side by side: per bone (rom, left) and by the whole-face
# fit to the markers on the skin (solve, right). Called by `sh cmake/bootstrap.sh demo`.
#   sh samples/demo.sh BUILD_DIR      (ROMFACE_DEMO_PROFILE=... to use another profile,
#                                      ROMFACE_DEMO_OUT=DIR for the headless images' folder)
# With a display ($DISPLAY or $WAYLAND_DISPLAY) it opens the viewer, looping; without one it
# renders a short sequence offscreen under xvfb-run and prints where the images are.
set -eu
build="${1:-build}"
samples="$(cd "$(dirname "$0")" && pwd)"
data="$samples/data"
viewer="$build/samples/viewer/romface_viewer"
model="$data/makehuman/makehuman_head_default_rig.glb"
profile="${ROMFACE_DEMO_PROFILE:-$data/animface.profile.json}"  # override to try another
mapping="$data/animface-makehuman.mapping.json"
take="$data/animface/AnimFace_JawMoCap.trc"
also="$data/animface/AnimFace_EyebrowsMoCap.trc $data/animface/AnimFace_CheeksMoCap.trc
$data/animface/AnimFace_NoseMoCap.trc"

if [ ! -x "$viewer" ]; then
  echo "romface demo: $viewer is not built (cmake --build $build --target romface_viewer)" >&2
  exit 1
fi
if [ ! -f "$profile" ]; then
  echo "romface demo: the performance profile $profile is missing." >&2
  echo "romface demo: build it first from the AnimFace takes with the romface tool:" >&2
  echo "  $build/editor_tools/cli/romface profile $data/animface/*.trc -o $profile" >&2
  echo "romface demo: (see romface profile --help for the cleaning options)" >&2
  exit 1
fi

set -- "$model" --profile "$profile" --mapping "$mapping" --take "$take" --method rom \
  --compare solve

if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
  echo "romface demo: opening the viewer (Space play/pause, M method, C compare, O markers, Esc quit)"
  exec "$viewer" "$@" --loop
fi

out="${ROMFACE_DEMO_OUT:-$build/demo_frames}"
if ! command -v xvfb-run >/dev/null 2>&1; then
  echo "romface demo: no display and no xvfb-run (apt-get install xvfb xauth)" >&2
  exit 1
fi
# -noreset: Xvfb resetting as the viewer leaves can make xvfb-run exit 5 after a good run.
xvfb_screen="-screen 0 1280x720x24 -noreset"
echo "romface demo: no display: rendering 24 frames of the four takes offscreen (xvfb-run)"
rm -rf "$out/video_frames"
rm -f "$out"/frame_*.png "$out/contact_sheet.png" "$out/take.mp4"
takes=""
for t in $also; do takes="$takes --also-take $t"; done
# shellcheck disable=SC2086  # $takes is a word list on purpose
xvfb-run -a -s "$xvfb_screen" "$viewer" "$@" $takes --markers --width 640 --height 480 \
  --frames 24 --out-dir "$out" >"$build/demo_frames.log"
tail -n 1 "$build/demo_frames.log"
echo "romface demo: 24 frames in $out/ (6 of each take; rom left, solve right)"
echo "romface demo:   $out/frame_0000.png  (the jaw take, frames 0-5)"
echo "romface demo:   $out/frame_0006.png  (the brows take, 6-11)"
echo "romface demo:   $out/frame_0012.png  (the cheeks take, 12-17)"
echo "romface demo:   $out/frame_0018.png  (the nose take, 18-23)"
echo "romface demo:   $out/frame_0023.png  (the nose take's end)"
echo "romface demo:   $out/contact_sheet.png  (all 24 in one image)"
# A video of the four takes when ffmpeg is installed (Debian package ffmpeg; not needed
# otherwise): the takes rendered again one after another at 10 frames a second of their time
# (each take's rate and frame count from its TRC header: floor((frames - 1) / rate * 10) + 1
# frames), encoded, renamed into place when whole; its frames then removed.
if command -v ffmpeg >/dev/null 2>&1; then
  video="$out/video_frames"
  # shellcheck disable=SC2086
  count=$(awk 'FNR == 3 { n += int(($3 - 1) * 10 / $1 + 1e-9) + 1 } END { print n }' "$take" $also)
  # shellcheck disable=SC2086
  seconds=$(awk 'FNR == 3 { s += ($3 - 1) / $1 } END { printf "%.1f", s }' "$take" $also)
  echo "romface demo: rendering the takes at 10 frames a second for take.mp4 ($count frames)"
  # shellcheck disable=SC2086
  if xvfb-run -a -s "$xvfb_screen" "$viewer" "$@" $takes --markers --width 640 --height 480 \
      --frames "$count" --fps 10 --out-dir "$video" >"$build/demo_video.log" &&
    ffmpeg -loglevel error -y -framerate 10 -i "$video/frame_%04d.png" -c:v libx264 \
      -pix_fmt yuv420p -f mp4 "$out/take.mp4.tmp" && mv "$out/take.mp4.tmp" "$out/take.mp4"; then
    echo "romface demo:   $out/take.mp4  (the four takes, $seconds s, 10 frames a second)"
  else
    rm -f "$out/take.mp4.tmp"
    echo "romface demo: ffmpeg could not write $out/take.mp4 (the frames are there)" >&2
  fi
  rm -rf "$video"
else
  echo "romface demo: (install ffmpeg for an MP4 of the take: apt-get install ffmpeg)"
fi
