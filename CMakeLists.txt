cmake_minimum_required(VERSION 3.25)
project(avpuppet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# dlib is about eight times slower without optimisation and with asserts.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

# ccache (scripts/setup installs it) keeps compiled objects between builds in the user's cache
# folder (~/.cache/ccache), so a fresh clone rebuilds only what changed since the last build on
# this machine. CCACHE_BASEDIR makes the cache independent of where the clone is;
# CCACHE_NOHASHDIR lets the -g build share it too.
option(AVP_CCACHE "Compile through ccache when it is installed" ON)
find_program(AVP_CCACHE_PROGRAM ccache)
if(AVP_CCACHE AND AVP_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
      CCACHE_NOHASHDIR=1 ${AVP_CCACHE_PROGRAM})
endif()

# LLVM's lld (scripts/setup installs it) links the test executables about 2.5 times faster than
# GNU gold and gold faster than the default ld.bfd (docs/measurements.md, "CI time"); the first
# of them the compiler can use is taken.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld AVP_HAVE_LLD)
check_linker_flag(CXX -fuse-ld=gold AVP_HAVE_GOLD)
if(AVP_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
elseif(AVP_HAVE_GOLD)
  add_link_options(-fuse-ld=gold)
endif()

# Unity builds of the stage libraries: each library's sources compiled AVP_UNITY_BATCH at a time
# as one translation unit, so the heavy headers (Eigen, OpenCV, dlib, nlohmann-json) are parsed
# once per batch instead of once per file.
option(AVP_UNITY "Compile each stage library in batches (unity build)" OFF)
set(AVP_UNITY_BATCH 6 CACHE STRING "Sources per unity batch")
# GoogleTest's header precompiled once for every test executable: 0.7-0.9 s less per test file,
# but off in the presets: on a cold build it bought nothing measurable (docs/measurements.md,
# "Empty-cache CI on a new machine"), and ccache reuses compiles with a precompiled header only
# with CCACHE_SLOPPINESS=pch_defines,time_macros (without it, a one-file change in a fresh clone
# recompiled every test: 7 min 58 s for CI instead of about 5).
option(AVP_TEST_PCH "Precompile gtest.h for the test executables" OFF)

option(AVP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Off: the tests labelled "unit" alone are not built (scripts/test's default runs them in the
# sanitizer build instead: each test once, where it checks most).
option(AVP_UNIT_TESTS "Build the unit tests" ON)
option(AVP_WERROR "Treat warnings as errors" OFF)
# The libFuzzer harnesses alone (the "fuzz" preset, scripts/fuzz): clang, with AVP_SANITIZE. Every
# library is compiled with -fsanitize=fuzzer-no-link (coverage for the fuzzer) and only what the
# harnesses link is built; no other test is.
option(AVP_FUZZ "Build the libFuzzer harnesses (clang) instead of the tests" OFF)

# -Wno-missing-field-initializers: GCC warns on C++20 designated initializers that leave
# members to their default member initializers, which is what they are for.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)
if(AVP_WERROR)
  add_compile_options(-Werror)
endif()
if(AVP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AVP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT AVP_SANITIZE)
    message(FATAL_ERROR "AVP_FUZZ needs clang (CXX=clang++-14) and AVP_SANITIZE: use the fuzz preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  # Every harness, so that the preset's build builds them and nothing else.
  add_custom_target(avp_fuzzers)
endif()

# OpenCV: only the modules avpuppet uses, as the targets opencv_core, opencv_imgproc and
# opencv_objdetect. opencv_videoio and opencv_imgcodecs pull ~210 shared libraries that cost
# every command ~0.3 s of start-up (video/CMakeLists.txt). OpenCV's own CMake package comes only
# with libopencv-dev, which installs every module (VTK with viz, ...); scripts/setup installs
# the module packages instead, so the libraries are found here.
include(cmake/opencv_modules.cmake)
avp_find_opencv_modules(4 core imgproc objdetect)
find_package(dlib REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)

include(cmake/avpuppet.cmake)
enable_testing()

add_subdirectory(src/avpuppet/core)
add_subdirectory(src/avpuppet/io)
add_subdirectory(src/avpuppet/http)
add_subdirectory(src/avpuppet/sql)
add_subdirectory(src/avpuppet/video)
add_subdirectory(src/avpuppet/detection)
add_subdirectory(src/avpuppet/landmarks)
add_subdirectory(src/avpuppet/tracking)
add_subdirectory(src/avpuppet/appearance)
add_subdirectory(src/avpuppet/articulatory)
add_subdirectory(src/avpuppet/pipeline)
add_subdirectory(src/avpuppet/personal)
add_subdirectory(src/avpuppet/gltf)
add_subdirectory(src/avpuppet/render)
add_subdirectory(src/avpuppet/avatar)
add_subdirectory(src/avpuppet/puppet)
add_subdirectory(src/avpuppet/live)
add_subdirectory(src/avpuppet/annotate)
add_subdirectory(src/avpuppet/eval)
add_subdirectory(src/avpuppet/transfer)
add_subdirectory(src/avpuppet/stimuli)
add_subdirectory(src/avpuppet/experiment)
add_subdirectory(src/avpuppet/analysis)
add_subdirectory(src/avpuppet/batch)
add_subdirectory(src/avpuppet/cli)
if(AVP_FUZZ)
  avp_write_fuzzer_list()
endif()
