# Sample tests: the viewer's model/pose code (Catch2) and headless renders checked by png_check.
if(NOT TARGET romface_viewer)
  return()
endif()

add_executable(viewer_model_tests viewer_model_tests.cpp)
target_link_libraries(viewer_model_tests PRIVATE romface_test_main romface_viewer_model)
target_include_directories(viewer_model_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
romface_target_warnings(viewer_model_tests)
catch_discover_tests(viewer_model_tests TEST_PREFIX "viewer_model: ")

find_path(ROMFACE_STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
add_executable(png_check png_check.cpp)
target_include_directories(png_check SYSTEM PRIVATE ${ROMFACE_STB_INCLUDE_DIR})
target_link_libraries(png_check PRIVATE ${ROMFACE_STB_LIBRARY} m)  # Debian's libstb
romface_target_warnings(png_check)

# Renders run under Xvfb with Mesa. xvfb-run -a races when two start at once: one at a time.
# -noreset: when its last client leaves, Xvfb resets and signals xvfb-run (SIGUSR1) again, and
# when that lands during xvfb-run's clean-up, its `rm -r` of the auth folder counts as failed and
# xvfb-run exits 5 whatever the viewer returned (3 of 30 runs here; 0 of 90 with -noreset).
find_program(ROMFACE_XVFB_RUN xvfb-run)
if(ROMFACE_XVFB_RUN)
  set(headless ${ROMFACE_XVFB_RUN} -a -s "-screen 0 1280x720x24 -noreset")
else()
  message(STATUS "xvfb-run not found: viewer render tests need a display")
  set(headless)
endif()
set(model "${ROMFACE_SAMPLE_DATA_DIR}/makehuman/makehuman_head_default_rig.glb")
set(shots "${CMAKE_CURRENT_BINARY_DIR}/viewer_shots")
file(MAKE_DIRECTORY "${shots}")

function(viewer_render name fixture)
  add_test(NAME "viewer: ${name}"
    COMMAND ${headless} $<TARGET_FILE:romface_viewer> ${model} --width 640 --height 480
            --no-labels ${ARGN})
  set_tests_properties("viewer: ${name}" PROPERTIES FIXTURES_SETUP ${fixture}
    RESOURCE_LOCK xvfb TIMEOUT 120)
endfunction()
viewer_render("renders the rest pose to PNG" viewer_rest --screenshot ${shots}/rest.png)
viewer_render("renders the rest pose again" viewer_rest_again --screenshot ${shots}/rest_again.png)
viewer_render("renders jaw=15 to PNG" viewer_jaw --screenshot ${shots}/jaw15.png --test-pose jaw=15)
viewer_render("renders a 3/4 view with pitch" viewer_three_quarter
  --screenshot ${shots}/three_quarter.png --yaw 35 --pitch 10)

function(viewer_check name fixtures)
  add_test(NAME "viewer: ${name}" COMMAND png_check ${ARGN})
  set_tests_properties("viewer: ${name}" PROPERTIES FIXTURES_REQUIRED "${fixtures}")
endfunction()
viewer_check("the face covers 10-70% of the frame and is shaded" viewer_rest
  coverage ${shots}/rest.png 0.10 0.70)
viewer_check("the 3/4 view covers 10-70% of the frame and is shaded" viewer_three_quarter
  coverage ${shots}/three_quarter.png 0.10 0.70)
viewer_check("jaw=15 still covers 10-70% of the frame (no exploded vertices)" viewer_jaw
  coverage ${shots}/jaw15.png 0.10 0.70)
# Regions are fractions of the rest image's face box: mouth = lower middle, forehead = top.
viewer_check("jaw=15 changes the mouth region" "viewer_rest;viewer_jaw"
  differ ${shots}/rest.png ${shots}/jaw15.png 0.30,0.70,0.70,0.95 0.10 1.0)
viewer_check("jaw=15 leaves the forehead unchanged" "viewer_rest;viewer_jaw"
  differ ${shots}/rest.png ${shots}/jaw15.png 0.20,0.03,0.80,0.30 0.0 0.002)
viewer_check("two renders of the same pose are identical" "viewer_rest;viewer_rest_again"
  identical ${shots}/rest.png ${shots}/rest_again.png)

function(viewer_expect_failure name expect)
  add_test(NAME "viewer: ${name}"
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${headless};$<TARGET_FILE:romface_viewer>;${ARGN}"
            "-DEXPECT=${expect}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
  set_tests_properties("viewer: ${name}" PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 120)
endfunction()
viewer_expect_failure("a missing model exits 1 naming the file"
  "no_such_head\\.glb: cannot open: No such file or directory"
  ${shots}/no_such_head.glb --screenshot ${shots}/never.png)
viewer_expect_failure("a directory as the model exits 1 naming it"
  "viewer_shots: is a directory, not a file"
  ${shots} --screenshot ${shots}/never.png)
viewer_expect_failure("a file that is not glTF exits 1 naming the file" "png_check\\.cpp"
  ${CMAKE_CURRENT_SOURCE_DIR}/png_check.cpp --screenshot ${shots}/never.png)
viewer_expect_failure("an unknown test-pose joint exits 1 naming the joint" "\"jawbone\""
  ${model} --screenshot ${shots}/never.png --test-pose jawbone=15)
viewer_expect_failure("a malformed test pose exits 1" "--test-pose: \"jaw\" is not JOINT=DEGREES"
  ${model} --screenshot ${shots}/never.png --test-pose jaw)
viewer_expect_failure("an unknown animation exits 1 naming it" "\"walk\" is not an animation"
  ${model} --screenshot ${shots}/never.png --animation walk)
viewer_expect_failure("an unknown option exits 1 naming it" "unknown option --frobnicate"
  ${model} --frobnicate)
viewer_expect_failure("a bad size exits 1" "--width: \"0\" is not a size"
  ${model} --width 0 --screenshot ${shots}/never.png)
viewer_expect_failure("a bad --rate-from exits 1" "--rate-from: \"frames\" is not header or time"
  ${model} --rate-from frames --screenshot ${shots}/never.png)

# ---- Hosting the runtime on the bundled data --------------------------------------------------
# The AnimFace jaw take (rest -> open -> rest, 60 Hz): the chin is lowest over frames 360-440
# (6.0-7.3 s), so 1.0 s is neutral and 6.75 s has the jaw open. The profile is built from the
# takes by `romface profile` (samples/data/animface.profile.json); override it for a local try.
set(ROMFACE_VIEWER_TEST_PROFILE "${ROMFACE_SAMPLE_DATA_DIR}/animface.profile.json" CACHE FILEPATH
    "Profile the viewer's take tests play the bundled takes with")
set(profile "${ROMFACE_VIEWER_TEST_PROFILE}")
set(mapping "${ROMFACE_SAMPLE_DATA_DIR}/animface-makehuman.mapping.json")
set(jaw_take "${ROMFACE_SAMPLE_DATA_DIR}/animface/AnimFace_JawMoCap.trc")
set(hosted --profile ${profile} --mapping ${mapping} --take ${jaw_take})

add_test(NAME "viewer: the sample profile exists"
  COMMAND ${CMAKE_COMMAND} -E cat ${profile})
set_tests_properties("viewer: the sample profile exists" PROPERTIES FIXTURES_SETUP viewer_profile
  FAIL_REGULAR_EXPRESSION "Error")

function(viewer_take_render name fixture)
  viewer_render("${name}" ${fixture} ${hosted} ${ARGN})
  set_tests_properties("viewer: ${name}" PROPERTIES FIXTURES_REQUIRED viewer_profile)
endfunction()
viewer_take_render("jaw take, neutral frame (1.0 s), rom" viewer_take_neutral
  --method rom --time 1.0 --screenshot ${shots}/take_neutral.png)
viewer_take_render("jaw take, jaw open (6.75 s), rom" viewer_take_open
  --method rom --time 6.75 --screenshot ${shots}/take_open.png)
viewer_take_render("jaw take, jaw open again" viewer_take_open_again
  --method rom --time 6.75 --screenshot ${shots}/take_open_again.png)
viewer_take_render("jaw take, rom beside direct" viewer_take_compare
  --method rom --compare direct --time 6.75 --screenshot ${shots}/take_compare.png)
viewer_take_render("jaw take with the marker overlay beside the head" viewer_take_markers
  --method rom --markers-beside --time 6.75 --screenshot ${shots}/take_markers.png)
viewer_take_render("jaw take with the markers on the face" viewer_take_markers_on_face
  --method rom --markers --time 6.75 --screenshot ${shots}/take_markers_on_face.png)

viewer_check("take, neutral: the face covers 10-70% of the frame" viewer_take_neutral
  coverage ${shots}/take_neutral.png 0.10 0.70)
viewer_check("take, jaw open: the face covers 10-70% of the frame" viewer_take_open
  coverage ${shots}/take_open.png 0.10 0.70)
viewer_check("take: the jaw opening changes the mouth region" "viewer_take_neutral;viewer_take_open"
  differ ${shots}/take_neutral.png ${shots}/take_open.png 0.30,0.70,0.70,0.95 0.15 1.0)
viewer_check("take: the jaw opening barely changes the forehead"
  "viewer_take_neutral;viewer_take_open"
  differ ${shots}/take_neutral.png ${shots}/take_open.png 0.20,0.03,0.80,0.30 0.0 0.005)
viewer_check("take: two runs give identical images" "viewer_take_open;viewer_take_open_again"
  identical ${shots}/take_open.png ${shots}/take_open_again.png)
viewer_check("take, compare: a face in the left half" viewer_take_compare
  foreground ${shots}/take_compare.png 0.0,0.0,0.5,1.0 0.10 0.90)
viewer_check("take, compare: a face in the right half" viewer_take_compare
  foreground ${shots}/take_compare.png 0.5,0.0,1.0,1.0 0.10 0.90)
viewer_check("take, overlay: markers left of the face" viewer_take_markers
  foreground ${shots}/take_markers.png 0.0,0.0,0.30,1.0 0.003 0.30)
# Labels: the method above each face of a --compare image and the take time in its lower left
# corner (the other image tests turn them off with --no-labels, which viewer_render passes).
function(viewer_labelled_render name fixture)
  add_test(NAME "viewer: ${name}"
    COMMAND ${headless} $<TARGET_FILE:romface_viewer> ${model} --width 640 --height 480 ${hosted}
            ${ARGN})
  set_tests_properties("viewer: ${name}" PROPERTIES FIXTURES_SETUP ${fixture}
    FIXTURES_REQUIRED viewer_profile RESOURCE_LOCK xvfb TIMEOUT 120)
endfunction()
viewer_labelled_render("jaw take, rom beside direct, labelled" viewer_take_compare_labels
  --method rom --compare direct --time 6.75 --screenshot ${shots}/take_compare_labels.png)
viewer_check("labels: a method name above the left face" "viewer_take_compare;viewer_take_compare_labels"
  pixels ${shots}/take_compare.png ${shots}/take_compare_labels.png 0.0,0.0,0.5,0.35 20 3000)
viewer_check("labels: a method name above the right face" "viewer_take_compare;viewer_take_compare_labels"
  pixels ${shots}/take_compare.png ${shots}/take_compare_labels.png 0.5,0.0,1.0,0.35 20 3000)
viewer_check("labels: the take time in the lower left corner" "viewer_take_compare;viewer_take_compare_labels"
  pixels ${shots}/take_compare.png ${shots}/take_compare_labels.png 0.0,0.9,0.4,1.0 20 5000)
viewer_check("labels: nothing else changes" "viewer_take_compare;viewer_take_compare_labels"
  pixels ${shots}/take_compare.png ${shots}/take_compare_labels.png 0.0,0.35,1.0,0.9 0 0)

# The tuning panel open on a bone, as docs/viewer.md's screenshot shows it (the interactive window
# with its panel, written after 60 frames); the tuning itself is tested without a window
# (viewer_tuning_tests).
viewer_take_render("the tuning panel open on levator05.L" viewer_tuning_panel
  --method rom --markers --tune levator05.L --time 6.0 --width 1280 --height 860
  --ui-screenshot ${shots}/tuning_panel.png)
viewer_check("tuning panel: the window screenshot is a readable PNG" viewer_tuning_panel
  identical ${shots}/tuning_panel.png ${shots}/tuning_panel.png)
viewer_expect_failure("--tune with a bone the mapping does not drive names it and suggests one"
  "--tune: \"levator05.X\" is not a bone of .*did you mean \"levator05.L\""
  ${model} ${hosted} --tune levator05.X --screenshot ${shots}/never.png)

# On the face: the markers and their lines are drawn over the head (the same framing as without
# them), nearly all inside its silhouette: a few jaw markers fall just below the chin.
viewer_check("take, overlay on the face: marker pixels inside the face's silhouette"
  "viewer_take_open;viewer_take_markers_on_face"
  inside ${shots}/take_markers_on_face.png ${shots}/take_open.png 2000 0.85)

# The .take path gives the same picture as the TRC path on the same (raw) frames.
add_executable(trc_to_take trc_to_take.cpp)
target_link_libraries(trc_to_take PRIVATE romface_tools_core romface::runtime)
romface_target_warnings(trc_to_take)
add_test(NAME "viewer: bake the jaw take to a raw .take" COMMAND trc_to_take ${jaw_take}
  ${shots}/jaw_raw.take)
set_tests_properties("viewer: bake the jaw take to a raw .take" PROPERTIES
  FIXTURES_SETUP viewer_raw_take)
viewer_render("baked .take, jaw open" viewer_baked_open --profile ${profile} --mapping ${mapping}
  --take ${shots}/jaw_raw.take --method rom --time 6.75 --screenshot ${shots}/baked_open.png)
set_tests_properties("viewer: baked .take, jaw open" PROPERTIES
  FIXTURES_REQUIRED "viewer_profile;viewer_raw_take")
viewer_check("a baked .take renders as its TRC does" "viewer_take_open;viewer_baked_open"
  identical ${shots}/take_open.png ${shots}/baked_open.png)

# A C3D of the jaw take (`romface convert`: the same floats, times (frame - 1) / 60) plays as
# its TRC does.
if(TARGET romface_cli)
  add_test(NAME "viewer: convert the jaw take to C3D"
    COMMAND $<TARGET_FILE:romface_cli> convert ${jaw_take} -o ${shots}/jaw.c3d)
  set_tests_properties("viewer: convert the jaw take to C3D" PROPERTIES FIXTURES_SETUP viewer_c3d_take)
  viewer_render("C3D take, jaw open" viewer_c3d_open --profile ${profile} --mapping ${mapping}
    --take ${shots}/jaw.c3d --method rom --time 6.75 --screenshot ${shots}/c3d_open.png)
  set_tests_properties("viewer: C3D take, jaw open" PROPERTIES
    FIXTURES_REQUIRED "viewer_profile;viewer_c3d_take")
  viewer_check("a C3D take renders as its TRC does" "viewer_take_open;viewer_c3d_open"
    identical ${shots}/take_open.png ${shots}/c3d_open.png)
  viewer_expect_failure("a C3D subject that is not in the take exits 1 naming it"
    "subject \"Matt\" is not in the file"
    ${model} --profile ${profile} --mapping ${mapping} --take ${shots}/jaw.c3d --subject Matt
    --screenshot ${shots}/never.png)
  set_tests_properties("viewer: a C3D subject that is not in the take exits 1 naming it" PROPERTIES
    FIXTURES_REQUIRED "viewer_profile;viewer_c3d_take")
endif()

add_test(NAME "viewer: --frames writes N numbered images and prints them"
  COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${headless};$<TARGET_FILE:romface_viewer>;${model};--width;320;--height;240;${hosted};--frames;6;--out-dir;${shots}/frames"
    "-DDIR=${shots}/frames" -DCOUNT=6 "-DSHEET=3 x 2 tiles of 320x240"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_frames.cmake)
set_tests_properties("viewer: --frames writes N numbered images and prints them" PROPERTIES
  RESOURCE_LOCK xvfb TIMEOUT 120 FIXTURES_REQUIRED viewer_profile FIXTURES_SETUP viewer_frames)
# The contact sheet's first tile is the first frame (tiles are frame-sized at 320 px).
viewer_check("--frames: the contact sheet's first tile is frame 0" viewer_frames
  tile ${shots}/frames/contact_sheet.png ${shots}/frames/frame_0000.png 0 0)
viewer_check("--frames: the contact sheet's last tile is frame 5" viewer_frames
  tile ${shots}/frames/contact_sheet.png ${shots}/frames/frame_0005.png 2 1)

# The headless demo as README's first command ends: frames, contact sheet, and take.mp4 when
# ffmpeg is installed (the test command installs it): 1590 frames at 60 Hz, 10 a second: 265.
add_test(NAME "demo: headless, it writes 24 frames, a contact sheet and an MP4 of the take"
  COMMAND ${CMAKE_COMMAND} "-DDEMO=${PROJECT_SOURCE_DIR}/samples/demo.sh" "-DBUILD=${CMAKE_BINARY_DIR}"
    "-DDIR=${shots}/demo" -DFRAMES=827 -DSECONDS=82.5 -DWIDTH=640 -DHEIGHT=480
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_demo.cmake)
set_tests_properties("demo: headless, it writes 24 frames, a contact sheet and an MP4 of the take"
  PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 600)

# ---- Live streams, on loopback only -----------------------------------------------------------
# live_stream_driver runs the viewer on --listen 127.0.0.1:0 (a free port, which it prints) and
# feeds it with `romface stream`, restarting the sender until the viewer exits, so the tests do
# not depend on when the viewer starts listening.
add_executable(live_stream_driver live_stream_driver.cpp)
romface_target_warnings(live_stream_driver)
set(live_viewer ${headless} $<TARGET_FILE:romface_viewer> ${model} --width 640 --height 480
    --profile ${profile} --mapping ${mapping} --method rom --listen 127.0.0.1:0)
if(TARGET romface_cli)
  # Frames 400-411 of the jaw take (6.67-6.85 s: the jaw wide open), again and again.
  set(live_sender $<TARGET_FILE:romface_cli> stream ${jaw_take} --to 127.0.0.1:@PORT@ --start 400
      --frames 12 --names-every 0.05)
  add_test(NAME "viewer: live --frames renders one image per arriving stream frame"
    COMMAND ${CMAKE_COMMAND}
      "-DCOMMAND=$<TARGET_FILE:live_stream_driver>;--timeout;90;--run;${live_viewer};--frames;3;--out-dir;${shots}/live;--sender;${live_sender}"
      "-DDIR=${shots}/live" -DCOUNT=3 "-DFRAME_LINE= stream frame 4(0[0-9]|1[01]) \\(solved"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_frames.cmake)
  set_tests_properties("viewer: live --frames renders one image per arriving stream frame"
    PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 120 FIXTURES_REQUIRED viewer_profile
    FIXTURES_SETUP viewer_live_frames)
  foreach(index 0 1 2)
    set(live_frame ${shots}/live/frame_000${index}.png)
    viewer_check("live frame ${index}: the jaw opening changes the mouth region"
      "viewer_take_neutral;viewer_live_frames"
      differ ${shots}/take_neutral.png ${live_frame} 0.30,0.70,0.70,0.95 0.15 1.0)
    viewer_check("live frame ${index}: the forehead is unchanged"
      "viewer_take_neutral;viewer_live_frames"
      differ ${shots}/take_neutral.png ${live_frame} 0.20,0.03,0.80,0.30 0.0 0.005)
  endforeach()

  # Frame 405 alone (6.75 s), one session after another: the live picture is the take's.
  add_test(NAME "viewer: live --screenshot renders after half a second of stream"
    COMMAND $<TARGET_FILE:live_stream_driver> --timeout 90 --pause 0.02
      --run ${live_viewer} --screenshot ${shots}/live_screenshot.png
      --sender $<TARGET_FILE:romface_cli> stream ${jaw_take} --to 127.0.0.1:@PORT@ --start 405
      --frames 1)
  set_tests_properties("viewer: live --screenshot renders after half a second of stream"
    PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 120 FIXTURES_REQUIRED viewer_profile
    FIXTURES_SETUP viewer_live_screenshot
    PASS_REGULAR_EXPRESSION "wrote [^\n]*live_screenshot\\.png \\(640x480, [0-9]+ MSAA samples, stream frame 405, solved")
  viewer_check("a live frame renders as the take's same frame does"
    "viewer_take_open;viewer_live_screenshot"
    identical ${shots}/take_open.png ${shots}/live_screenshot.png)
  # NatNet: `romface stream --natnet-server` on a free port (it prints it, then waits for a
  # client); the viewer connects with --natnet. Frame 405 (the jaw open) again and again in 4.1:
  # the picture must be the take's same frame; frames 400-411 in 3.0 for --frames.
  set(natnet_viewer ${headless} $<TARGET_FILE:romface_viewer> ${model} --width 640 --height 480
      --profile ${profile} --mapping ${mapping} --method rom --natnet 127.0.0.1:@PORT@)
  add_test(NAME "viewer: NatNet 4.1 --screenshot renders the jaw open as the take does"
    COMMAND $<TARGET_FILE:live_stream_driver> --timeout 90 --server-first
      --run ${natnet_viewer} --marker-set Face --screenshot ${shots}/natnet_screenshot.png
      --sender $<TARGET_FILE:romface_cli> stream ${jaw_take} --natnet-server --command-port 0
      --data-port 0 --bitstream 4.1 --start 405 --end 405 --loop)
  set_tests_properties("viewer: NatNet 4.1 --screenshot renders the jaw open as the take does"
    PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 120 FIXTURES_REQUIRED viewer_profile
    FIXTURES_SETUP viewer_natnet_screenshot
    PASS_REGULAR_EXPRESSION "wrote [^\n]*natnet_screenshot\\.png \\(640x480, [0-9]+ MSAA samples, stream frame [0-9]+, solved")
  # NatNet carries float metres, so markers come back within float rounding of the take's
  # millimetres (~1e-5 mm): a handful of edge pixels may differ, no more than 0.1 %.
  viewer_check("a NatNet live frame renders as the take's same frame does"
    "viewer_take_open;viewer_natnet_screenshot"
    differ ${shots}/take_open.png ${shots}/natnet_screenshot.png 0,0,1,1 0.0 0.001)
  # A 4.0 server that leaves the precision timestamp out of its frames (as the NatNet SDK's
  # PacketClient.cpp reads 4.0): the same picture.
  add_test(NAME "viewer: NatNet 4.0 without the precision timestamp --screenshot renders the jaw open"
    COMMAND $<TARGET_FILE:live_stream_driver> --timeout 90 --server-first
      --run ${natnet_viewer} --marker-set Face --screenshot ${shots}/natnet_4_0_screenshot.png
      --sender $<TARGET_FILE:romface_cli> stream ${jaw_take} --natnet-server --command-port 0
      --data-port 0 --bitstream 4.0 --no-precision-timestamp --start 405 --end 405 --loop)
  set_tests_properties("viewer: NatNet 4.0 without the precision timestamp --screenshot renders the jaw open"
    PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 120 FIXTURES_REQUIRED viewer_profile
    FIXTURES_SETUP viewer_natnet_4_0_screenshot
    PASS_REGULAR_EXPRESSION "wrote [^\n]*natnet_4_0_screenshot\\.png \\(640x480, [0-9]+ MSAA samples, stream frame [0-9]+, solved")
  viewer_check("a NatNet 4.0 frame without the precision timestamp renders as the take's same frame does"
    "viewer_take_open;viewer_natnet_4_0_screenshot"
    differ ${shots}/take_open.png ${shots}/natnet_4_0_screenshot.png 0,0,1,1 0.0 0.001)
  add_test(NAME "viewer: NatNet 3.0 --frames renders one image per arriving frame"
    COMMAND ${CMAKE_COMMAND}
      "-DCOMMAND=$<TARGET_FILE:live_stream_driver>;--timeout;90;--server-first;--run;${natnet_viewer};--frames;3;--out-dir;${shots}/natnet;--sender;$<TARGET_FILE:romface_cli>;stream;${jaw_take};--natnet-server;--command-port;0;--data-port;0;--bitstream;3.0;--start;400;--end;411;--loop"
      "-DDIR=${shots}/natnet" -DCOUNT=3 "-DFRAME_LINE= stream frame [0-9]+ \\(solved"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_frames.cmake)
  set_tests_properties("viewer: NatNet 3.0 --frames renders one image per arriving frame"
    PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 120 FIXTURES_REQUIRED viewer_profile
    FIXTURES_SETUP viewer_natnet_frames)
  foreach(index 0 1 2)
    viewer_check("NatNet frame ${index}: the jaw opening changes the mouth region"
      "viewer_take_neutral;viewer_natnet_frames"
      differ ${shots}/take_neutral.png ${shots}/natnet/frame_000${index}.png 0.30,0.70,0.70,0.95 0.15 1.0)
  endforeach()
endif()

# No NatNet server: a bound socket that never answers would need a helper; a free port where
# nobody listens is the same to the client (its NAT_CONNECTs go unanswered).
add_test(NAME "viewer: --natnet without a server fails after --live-timeout with the client's message"
  COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${headless};$<TARGET_FILE:romface_viewer>;${model};--width;320;--height;240;--profile;${profile};--mapping;${mapping};--natnet;127.0.0.1:9;--frames;1;--out-dir;${shots}/natnet_never;--live-timeout;3"
    "-DEXPECT=^romface_viewer: no live frame arrived within 3 s on natnet 127\\.0\\.0\\.1:9: no NatNet server answered at 127\\.0\\.0\\.1:9 within 2 s \\(still trying\\): is Motive running with streaming on \\(Settings > Streaming\\), and is this its address and command port\\?\n$"
    -DMAX_SECONDS=6 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
set_tests_properties("viewer: --natnet without a server fails after --live-timeout with the client's message"
  PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 60 FIXTURES_REQUIRED viewer_profile)

add_test(NAME "viewer: live --frames without a stream fails after --live-timeout naming the address"
  COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${live_viewer};--frames;3;--out-dir;${shots}/live_never;--live-timeout;1"
    "-DEXPECT=^romface_viewer: no live frame arrived within 1 s on udp 127\\.0\\.0\\.1:[0-9]+: nothing received yet: is a sender running and sending to 127\\.0\\.0\\.1:[0-9]+ \\(romface stream TAKE --to 127\\.0\\.0\\.1:[0-9]+, or the capture system's stream settings\\)\\? Check the port and any firewall\\.\n$"
    -DMAX_SECONDS=4 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
set_tests_properties("viewer: live --frames without a stream fails after --live-timeout naming the address"
  PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 60 FIXTURES_REQUIRED viewer_profile)
viewer_expect_failure("--fps with --listen exits 1" "--fps is for takes: with --listen"
  ${model} --profile ${profile} --mapping ${mapping} --listen 127.0.0.1:0 --frames 3
  --out-dir ${shots}/never --fps 30)

viewer_expect_failure("a missing profile exits 1 naming the file" "no_such\\.profile\\.json"
  ${model} --profile ${shots}/no_such.profile.json --mapping ${mapping} --take ${jaw_take}
  --screenshot ${shots}/never.png)
viewer_expect_failure("a mapping bone not in the model exits 1 with the runtime's suggestion"
  "bone \"jaww\" is not in the skeleton \\(did you mean \"jaw\"\\?\\)"
  ${model} --profile ${profile} --mapping ${CMAKE_CURRENT_SOURCE_DIR}/data/misspelt_bone.mapping.json
  --take ${jaw_take} --screenshot ${shots}/never.png)
set_tests_properties("viewer: a mapping bone not in the model exits 1 with the runtime's suggestion"
  PROPERTIES FIXTURES_REQUIRED viewer_profile)
viewer_expect_failure("an unknown method exits 1 naming it" "--method: \"romm\" is not a method"
  ${model} ${hosted} --method romm --screenshot ${shots}/never.png)
viewer_expect_failure("a take without a profile exits 1" "--profile, --mapping and --take"
  ${model} --take ${jaw_take} --screenshot ${shots}/never.png)

add_executable(viewer_host_tests viewer_host_tests.cpp)
target_link_libraries(viewer_host_tests PRIVATE romface_test_main romface_viewer_model)
target_include_directories(viewer_host_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
romface_target_warnings(viewer_host_tests)
catch_discover_tests(viewer_host_tests TEST_PREFIX "viewer_host: ")

# Under the sanitizers (ROMFACE_SANITIZE with address): the viewer's renders leave LeakSanitizer
# reports of ~112 bytes allocated inside Mesa's GL driver, which glfwTerminate has unloaded by
# the time LSan reports, so the frames cannot be named or suppressed by library. In the tests
# that render under Xvfb (RESOURCE_LOCK xvfb) the leak check alone is off; AddressSanitizer's
# memory checks and UBSan stay on, and every other test keeps the leak check.
if(ROMFACE_SANITIZE MATCHES "(^|,)address(,|$)")
  get_property(viewer_tests DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS viewer_tests)
    get_test_property("${t}" RESOURCE_LOCK lock)
    if(lock STREQUAL "xvfb")
      set_property(TEST "${t}" APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
    endif()
  endforeach()
endif()

# The designer's loop (samples/viewer/mapping_tuner.h) without a window.
add_executable(viewer_tuning_tests viewer_tuning_tests.cpp)
target_link_libraries(viewer_tuning_tests PRIVATE romface_test_main romface_viewer_model)
target_include_directories(viewer_tuning_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
romface_target_warnings(viewer_tuning_tests)
catch_discover_tests(viewer_tuning_tests TEST_PREFIX "viewer_tuning: ")
