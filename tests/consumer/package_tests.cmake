# The package as users install it (included by tests/CMakeLists.txt). Two installs, each made by
# a fixture and then moved to another folder: this build (static runtime, tools, viewer), and a
# second, runtime-only build with ROMFACE_BUILD_SHARED=ON made inside the test. C consumers are
# built against each moved tree with plain `pkg-config --cflags --libs romface` and with
# find_package(romface CONFIG) (the project in tests/consumer), and run.
set(pkg_dir ${CMAKE_CURRENT_LIST_DIR})
set(pkg_work ${CMAKE_CURRENT_BINARY_DIR}/package)
find_program(ROMFACE_PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
# The README example's arguments: the bundled jaw take (from the static install's samples; the
# shared runtime-only install has none, its consumers read the source tree's).
function(romface_readme_args out data)
  set(${out} "${data}/animface.profile.json ${data}/animface-makehuman.mapping.json"
      " ${data}/animface/AnimFace_JawMoCap.take")
  string(JOIN "" ${out} ${${out}})
  set(${out} "${${out}}" PARENT_SCOPE)
endfunction()
romface_readme_args(pkg_static_args
                    ${pkg_work}/static/moved/${CMAKE_INSTALL_DATADIR}/romface/samples)
romface_readme_args(pkg_shared_args ${ROMFACE_SAMPLE_DATA_DIR})
# A sanitizer build's static library needs its consumers linked with the sanitizers too.
set(pkg_flags "")
if(ROMFACE_SANITIZE)
  set(pkg_flags -fsanitize=${ROMFACE_SANITIZE})
endif()
set(pkg_tools -DC_COMPILER=${CMAKE_C_COMPILER} -DPKG_CONFIG=${ROMFACE_PKG_CONFIG}
    -DREADELF=${CMAKE_READELF} -DNM=${CMAKE_NM} -DLIBDIR=${CMAKE_INSTALL_LIBDIR})

# What every install holds (relative to its prefix), from the sources so nothing new is missed.
set(pkg_cmake ${CMAKE_INSTALL_LIBDIR}/cmake/romface)
set(pkg_files include/romface/romface.h ${CMAKE_INSTALL_LIBDIR}/pkgconfig/romface.pc
    ${pkg_cmake}/romfaceConfig.cmake ${pkg_cmake}/romfaceConfigVersion.cmake
    ${pkg_cmake}/romfaceTargets.cmake ${CMAKE_INSTALL_DOCDIR}/README.md)
file(GLOB pkg_schemas RELATIVE ${PROJECT_SOURCE_DIR}/runtime/schema
     ${PROJECT_SOURCE_DIR}/runtime/schema/*.schema.json)
list(TRANSFORM pkg_schemas PREPEND ${CMAKE_INSTALL_DATADIR}/romface/schema/)
file(GLOB pkg_docs RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/docs/*.md
     ${PROJECT_SOURCE_DIR}/docs/images/*.png)
list(TRANSFORM pkg_docs PREPEND ${CMAKE_INSTALL_DOCDIR}/)
list(APPEND pkg_files ${pkg_schemas} ${pkg_docs})
# This build's install adds the static library, the programs, the sample data and its licences.
set(pkg_static_files ${pkg_files} ${CMAKE_INSTALL_LIBDIR}/libromface.a bin/romface)
if(TARGET romface_viewer)
  list(APPEND pkg_static_files bin/romface_viewer)
endif()
file(GLOB_RECURSE pkg_notes RELATIVE ${PROJECT_SOURCE_DIR}/samples/data
     ${PROJECT_SOURCE_DIR}/samples/data/*ATTRIBUTION* ${PROJECT_SOURCE_DIR}/samples/data/*LICENSE*
     ${PROJECT_SOURCE_DIR}/samples/data/README.md)
list(TRANSFORM pkg_notes PREPEND ${CMAKE_INSTALL_DATADIR}/romface/samples/)
list(APPEND pkg_static_files ${pkg_notes}
     ${CMAKE_INSTALL_DATADIR}/romface/samples/animface/AnimFace_JawMoCap.take)
string(JOIN "|" pkg_static_files ${pkg_static_files})
set(pkg_shared_files ${pkg_files} ${CMAKE_INSTALL_LIBDIR}/libromface.so
    ${CMAKE_INSTALL_LIBDIR}/libromface.so.${PROJECT_VERSION_MAJOR}
    ${CMAKE_INSTALL_LIBDIR}/libromface.so.${PROJECT_VERSION})
string(JOIN "|" pkg_shared_files ${pkg_shared_files})

# romface_package_test(NAME FIXTURE_PROPERTY FIXTURE SCRIPT ARGS...): cmake ARGS -P SCRIPT.
function(romface_package_test name fixture_property fixture script)
  add_test(NAME "${name}" COMMAND ${CMAKE_COMMAND} ${ARGN} -P ${pkg_dir}/${script})
  set_tests_properties("${name}" PROPERTIES ${fixture_property} ${fixture})
endfunction()

romface_package_test(
  "package: install this build and move it: the programs, header, library, .pc, CMake files, schemas, docs and licence notes are there, romface --version and romface_viewer --help run"
  FIXTURES_SETUP romface_static_install install_package.cmake
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${pkg_work}/static
  "-DEXPECT_FILES=${pkg_static_files}" -DEXPECT_VERSION=${PROJECT_VERSION})
# The shared runtime: configured, built and installed inside the test (runtime only), then moved.
string(JOIN "|" pkg_configure -DROMFACE_BUILD_SHARED=ON -DCMAKE_INSTALL_LIBDIR=${CMAKE_INSTALL_LIBDIR}
       -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
       -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER}
       -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
romface_package_test("package: a runtime-only ROMFACE_BUILD_SHARED build installs and moves"
  FIXTURES_SETUP romface_shared_install install_package.cmake
  -DPROJECT_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${pkg_work}/shared
  "-DCONFIGURE_ARGS=${pkg_configure}" "-DEXPECT_FILES=${pkg_shared_files}")
set_tests_properties("package: a runtime-only ROMFACE_BUILD_SHARED build installs and moves"
  PROPERTIES TIMEOUT 600)
romface_package_test(
  "package: the shared runtime exports only the romface_ C API the header declares (nm -D) and has the SONAME libromface.so.0"
  FIXTURES_REQUIRED romface_shared_install check_exports.cmake
  ${pkg_tools} -DPREFIX=${pkg_work}/shared/moved)

# romface_package_consumer(NAME LINKAGE MODE SOURCE [ARGS args] [EXIT code] [REGEX regex]
# [OUTPUT text]): a C consumer built against the moved static or shared install and run; its
# output must match REGEX, or be OUTPUT exactly.
function(romface_package_consumer name linkage mode source)
  cmake_parse_arguments(PARSE_ARGV 4 arg "" "ARGS;EXIT;REGEX;OUTPUT" "")
  string(MAKE_C_IDENTIFIER "${name}" work)
  set(exit_arg "")
  if(DEFINED arg_EXIT)
    set(exit_arg -DEXPECT_EXIT=${arg_EXIT})
  endif()
  set(flags "")
  if(linkage STREQUAL "static")
    set(flags "${pkg_flags}")
  endif()
  romface_package_test("${name}" FIXTURES_REQUIRED romface_${linkage}_install
    run_consumer_test.cmake ${pkg_tools} -DPREFIX=${pkg_work}/${linkage}/moved -DMODE=${mode}
    -DLINKAGE=${linkage} -DSOURCE_DIR=${pkg_dir} -DWORK_DIR=${pkg_work}/consumers/${work}
    -DCONSUMER_SOURCE=${source} "-DCONSUMER_ARGS=${arg_ARGS}" ${exit_arg}
    "-DCONSUMER_FLAGS=${flags}"
    "-DEXPECT_REGEX=${arg_REGEX}" "-DEXPECT_OUTPUT=${arg_OUTPUT}")
endfunction()

# The README's C example, extracted from README.md, built against each moved install and run on
# the bundled data: the jaw must open (its rotation's x reaches 0.1) during the jaw take. It loads
# and solves, so a static runtime without its C++ runtime libraries would not link.
set(pkg_readme ${PROJECT_SOURCE_DIR}/README.md)
set(pkg_jaw "jaw rotation x=\\+0\\.1")
romface_package_consumer(
  "package: the README's C example links with plain pkg-config --cflags --libs romface against the moved static install and runs"
  static pkg-config ${pkg_readme} ARGS "${pkg_static_args}" REGEX "${pkg_jaw}")
romface_package_consumer(
  "package: the README's C example builds against the installed package and runs"
  static cmake ${pkg_readme} ARGS "${pkg_static_args}" REGEX "${pkg_jaw}")
romface_package_consumer(
  "package: the README's C example links with pkg-config against the moved shared install and runs"
  shared pkg-config ${pkg_readme} ARGS "${pkg_shared_args}" REGEX "${pkg_jaw}")
romface_package_consumer(
  "package: the README's C example builds with find_package(romface CONFIG) against the moved shared install and runs"
  shared cmake ${pkg_readme} ARGS "${pkg_shared_args}" REGEX "${pkg_jaw}")
# Load errors are C++ exceptions inside the library (json_reader.h): through the shared library's
# C boundary they must come out as a result and a message.
romface_package_consumer(
  "package: through the shared runtime a bad mapping is an error message, not an exception"
  shared pkg-config ${pkg_readme}
  ARGS "${ROMFACE_SAMPLE_DATA_DIR}/animface.profile.json ${ROMFACE_TEST_DATA_DIR}/mapping-cases/wrong_version.mapping.json ${ROMFACE_SAMPLE_DATA_DIR}/animface/AnimFace_JawMoCap.take"
  EXIT 1 OUTPUT "${ROMFACE_TEST_DATA_DIR}/mapping-cases/wrong_version.mapping.json: version: version 2 is not supported (this library reads version 1)\n")
