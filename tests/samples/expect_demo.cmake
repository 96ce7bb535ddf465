# The headless demo as a newcomer runs it (no display): samples/demo.sh BUILD must exit 0 and
# write 24 frames and a contact sheet into DIR, naming them; with ffmpeg on the PATH, also
# DIR/take.mp4 holding the four takes one after another (FRAMES frames of WIDTHxHEIGHT at 10 a second, checked with
# ffprobe) and no leftover video frames; without ffmpeg, the line saying how to get one.
# cmake -DDEMO=samples/demo.sh -DBUILD=... -DDIR=... -DFRAMES=827 -DSECONDS=82.5 -P expect_demo.cmake
file(REMOVE_RECURSE "${DIR}")
execute_process(
  COMMAND env -u DISPLAY -u WAYLAND_DISPLAY "ROMFACE_DEMO_OUT=${DIR}" sh "${DEMO}" "${BUILD}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the demo exited ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
file(GLOB frames "${DIR}/frame_*.png")
list(LENGTH frames written)
if(NOT written EQUAL 24)
  message(FATAL_ERROR "expected 24 frames in ${DIR}, found ${written}\nstdout: ${out}")
endif()
foreach(name frame_0000.png frame_0006.png frame_0012.png frame_0018.png frame_0023.png
             contact_sheet.png)
  if(NOT EXISTS "${DIR}/${name}")
    message(FATAL_ERROR "${DIR}/${name} is missing\nstdout: ${out}")
  endif()
  string(FIND "${out}" "${DIR}/${name}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the demo does not print ${DIR}/${name}:\n${out}")
  endif()
endforeach()
find_program(FFMPEG ffmpeg)
find_program(FFPROBE ffprobe)
if(NOT FFMPEG OR NOT FFPROBE)
  string(FIND "${out}" "install ffmpeg for an MP4 of the take" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "without ffmpeg the demo should say how to get an MP4:\n${out}")
  endif()
  message(STATUS "ffmpeg is not installed: the demo's MP4 is not tested here\n${out}")
  return()
endif()
if(NOT EXISTS "${DIR}/take.mp4" OR EXISTS "${DIR}/take.mp4.tmp" OR EXISTS "${DIR}/video_frames")
  message(FATAL_ERROR "expected ${DIR}/take.mp4 and no take.mp4.tmp or video_frames\n"
                      "stdout: ${out}\nstderr: ${err}")
endif()
string(FIND "${out}" "${DIR}/take.mp4  (the four takes, ${SECONDS} s, 10 frames a second)" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the demo does not print ${DIR}/take.mp4 with the take's length:\n${out}")
endif()
execute_process(
  COMMAND "${FFPROBE}" -v error -count_frames -select_streams v:0
          -show_entries stream=codec_name,width,height,nb_read_frames,r_frame_rate
          -of default=noprint_wrappers=1 "${DIR}/take.mp4"
  RESULT_VARIABLE rc OUTPUT_VARIABLE probe ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ffprobe cannot read ${DIR}/take.mp4: ${err}")
endif()
foreach(expected "codec_name=h264" "width=${WIDTH}" "height=${HEIGHT}" "r_frame_rate=10/1"
                 "nb_read_frames=${FRAMES}")
  string(FIND "${probe}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "take.mp4: expected ${expected}, ffprobe says:\n${probe}")
  endif()
endforeach()
message(STATUS "the demo:\n${out}\ntake.mp4:\n${probe}")
