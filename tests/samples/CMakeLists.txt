# Sample tests: the viewer's model/pose code (Catch2) and headless renders checked by png_check.
if(NOT TARGET romface_viewer)
  return()
endif()

add_executable(viewer_model_tests viewer_model_tests.cpp)
target_link_libraries(viewer_model_tests PRIVATE romface_test_main romface_viewer_model)
romface_target_warnings(viewer_model_tests)
catch_discover_tests(viewer_model_tests TEST_PREFIX "viewer_model: ")

find_path(ROMFACE_STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
add_executable(png_check png_check.cpp)
target_include_directories(png_check SYSTEM PRIVATE ${ROMFACE_STB_INCLUDE_DIR})
romface_target_warnings(png_check)

# Renders run under Xvfb with Mesa. xvfb-run -a races when two start at once: one at a time.
find_program(ROMFACE_XVFB_RUN xvfb-run)
if(ROMFACE_XVFB_RUN)
  set(headless ${ROMFACE_XVFB_RUN} -a -s "-screen 0 1280x720x24")
else()
  message(STATUS "xvfb-run not found: viewer render tests need a display")
  set(headless)
endif()
set(model "${ROMFACE_SAMPLE_DATA_DIR}/makehuman/makehuman_head_default_rig.glb")
set(shots "${CMAKE_CURRENT_BINARY_DIR}/viewer_shots")
file(MAKE_DIRECTORY "${shots}")

function(viewer_render name fixture)
  add_test(NAME "viewer: ${name}"
    COMMAND ${headless} $<TARGET_FILE:romface_viewer> ${model} --width 640 --height 480 ${ARGN})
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
  "no_such_head\\.glb: cannot open the file"
  ${shots}/no_such_head.glb --screenshot ${shots}/never.png)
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
