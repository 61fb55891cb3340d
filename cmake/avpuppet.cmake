# avp_library(NAME SOURCES a.cpp ... DEPS lib ...)
#   One static library per pipeline stage: target avpuppet_<NAME>, alias avpuppet::<NAME>.
function(avp_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(avpuppet_${name} STATIC ${ARG_SOURCES})
  add_library(avpuppet::${name} ALIAS avpuppet_${name})
  set_target_properties(avpuppet_${name} PROPERTIES UNITY_BUILD ${AVP_UNITY}
                        UNITY_BUILD_BATCH_SIZE ${AVP_UNITY_BATCH})
  if(AVP_UNITY AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # A class of one source file with a member of that file's anonymous namespace is fine; in a
    # batch GCC takes the file for a header and warns.
    target_compile_options(avpuppet_${name} PRIVATE -Wno-subobject-linkage)
  endif()
  target_include_directories(avpuppet_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(avpuppet_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# Test labels:
#   unit     no ../shared/data; runs in both presets (the sanitizer build runs only these and
#            "asan"). A unit test may need what scripts/setup installs (dlib's model, ffmpeg).
#   data     reads ../shared/data (or $AVP_DATA_DIR); skips without it, fails without it when
#            AVP_REQUIRE_DATA=1 (.ci/run). Release build only: not even built under sanitizers.
#   asan     the few short data tests that reach code the unit tests cannot (dlib models, real
#            decoding): built and run under the sanitizers too.
#   browser  drives a page in headless Chromium; release build only (once is enough: the server
#            code under it is the unit tests' too).
# A test that skips everything exits 77 (SKIP_RETURN_CODE), which CTest shows as "Skipped".
# COST orders the long tests first (CTest starts the highest cost first, so that ctest -j2 does
# not end on one long test): seconds, measured alone on the 2-core machine, in the build where
# the test is longest (the sanitizer build for unit tests that are slow there). Tests under
# about 3 s go without. The browser tests share a RESOURCE_LOCK: each mostly waits on Chromium
# and video playback, so two side by side would leave both cores idle.

# Sets ARG_LABELS to "unit" when none were given, and returns from the calling function when a
# test with these labels does not belong in this build (under the sanitizers: unit and asan
# tests only, no browser tests; with AVP_UNIT_TESTS off: no test labelled "unit" alone, which
# are the ones the sanitizer build runs).
macro(avp_test_labels_or_return)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(AVP_FUZZ)  # the fuzz build has the harnesses alone
    return()
  endif()
  if(AVP_SANITIZE AND (NOT ("unit" IN_LIST ARG_LABELS OR "asan" IN_LIST ARG_LABELS)
                       OR "browser" IN_LIST ARG_LABELS))
    return()
  endif()
  if(NOT AVP_UNIT_TESTS AND ARG_LABELS STREQUAL "unit")
    return()
  endif()
endmacro()

# Under the sanitizers, a test executable's own code is compiled without UBSan (AddressSanitizer
# stays: it defines __SANITIZE_ADDRESS__, which changes inline library code such as Eigen's
# allocator, so code with and without it must not be mixed). The libraries under test keep both;
# UBSan's checks on GoogleTest's macros and the tests' own arithmetic cost about a sixth of the
# tests' compile time and check no product code (docs/measurements.md, "CI time").
function(avp_test_compile_options target)
  if(AVP_SANITIZE)
    target_compile_options(${target} PRIVATE -fno-sanitize=undefined)
  endif()
endfunction()

function(avp_test_properties name labels cost)
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77
    ENVIRONMENT "AVP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(cost)
    set_tests_properties(${name} PROPERTIES COST ${cost})
  endif()
  if("browser" IN_LIST labels)
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK chromium)
  endif()
endfunction()

# avp_test(stage/foo_test SOURCES foo_test.cpp DEPS lib ... [LABELS data] [COST seconds])
#   A GoogleTest executable registered with CTest as stage/foo_test (label "unit" unless
#   given). Under the sanitizers, a test this build does not run is not built either.
function(avp_test name)
  cmake_parse_arguments(ARG "" "COST" "SOURCES;DEPS;LABELS" ${ARGN})
  avp_test_labels_or_return()
  if(AVP_TEST_GROUPS AND ARG_LABELS STREQUAL "unit")
    avp_add_to_unit_group(${name} "${ARG_SOURCES}" "${ARG_DEPS}" "${ARG_COST}")
    return()
  endif()
  string(REPLACE "/" "_" target ${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} avpuppet_gtest_main)
  avp_test_compile_options(${target})
  if(AVP_TEST_PCH)
    target_precompile_headers(${target} REUSE_FROM avpuppet_gtest_main)
    if(NOT AVP_SANITIZE)
      # GCC 12 at -O2 with the header precompiled reports std::string copies in the tests as out
      # of bounds or overflowing (-Warray-bounds, -Wstringop-overflow: false positives inside
      # libstdc++); the sanitizer build checks the tests' memory at run time instead.
      target_compile_options(${target} PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
    endif()
  endif()
  add_test(NAME ${name} COMMAND ${target})
  avp_test_properties(${name} "${ARG_LABELS}" "${ARG_COST}")
endfunction()

# The unit tests of one stage (label "unit" alone) are compiled into one executable,
# <stage>_unit_tests, in unity batches like the libraries: GoogleTest's and the stage's headers
# are parsed once per batch instead of once per file, and one link replaces five (a third less
# compile time for the tests, measured in docs/measurements.md). Each test file is still its own
# CTest test, stage/foo_test, which runs the executable on that file's suites only
# (--gtest_filter), so tests still run in parallel and apart from each other.
option(AVP_TEST_GROUPS "One executable for the unit tests of each stage" ON)

# The GoogleTest suites a test file defines (TEST, TEST_F, TEST_P), as a --gtest_filter pattern.
function(avp_gtest_filter out)
  set(suites)
  foreach(source IN LISTS ARGN)
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${source} lines REGEX "^[ \t]*TEST(_F|_P)?\\(")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*TEST(_F|_P)?\\([ \t]*([A-Za-z0-9_]+).*" "\\2" suite "${line}")
      list(APPEND suites ${suite})
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES suites)
  if(NOT suites)
    message(FATAL_ERROR "avp_test: no TEST, TEST_F or TEST_P suite in ${ARGN}")
  endif()
  set(patterns)
  foreach(suite IN LISTS suites)
    # TEST_P's tests are named Instantiation/Suite.Test/N.
    list(APPEND patterns "${suite}.*" "*/${suite}.*")
  endforeach()
  list(JOIN patterns ":" filter)
  set(${out} "${filter}" PARENT_SCOPE)
endfunction()

function(avp_add_to_unit_group name sources deps cost)
  set_property(DIRECTORY APPEND PROPERTY AVP_UNIT_TESTS ${name})
  set_property(DIRECTORY APPEND PROPERTY AVP_UNIT_SOURCES ${sources})
  set_property(DIRECTORY APPEND PROPERTY AVP_UNIT_DEPS ${deps})
  avp_gtest_filter(filter ${sources})
  string(REPLACE "/" "_" key ${name})
  set_property(DIRECTORY PROPERTY AVP_UNIT_FILTER_${key} "${filter}")
  set_property(DIRECTORY PROPERTY AVP_UNIT_COST_${key} "${cost}")
  get_property(deferred DIRECTORY PROPERTY AVP_UNIT_GROUP_DEFERRED)
  if(NOT deferred)
    set_property(DIRECTORY PROPERTY AVP_UNIT_GROUP_DEFERRED ON)
    cmake_language(DEFER CALL avp_unit_group)
  endif()
endfunction()

# Called at the end of a stage's CMakeLists.txt (deferred by its first unit test).
function(avp_unit_group)
  get_filename_component(stage ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(target ${stage}_unit_tests)
  get_property(tests DIRECTORY PROPERTY AVP_UNIT_TESTS)
  get_property(sources DIRECTORY PROPERTY AVP_UNIT_SOURCES)
  get_property(deps DIRECTORY PROPERTY AVP_UNIT_DEPS)
  list(REMOVE_DUPLICATES sources)
  list(REMOVE_DUPLICATES deps)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE ${deps} avpuppet_gtest_main)
  avp_test_compile_options(${target})
  set_target_properties(${target} PROPERTIES UNITY_BUILD ${AVP_UNITY}
                        UNITY_BUILD_BATCH_SIZE ${AVP_UNITY_BATCH})
  if(AVP_UNITY AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
  foreach(name IN LISTS tests)
    string(REPLACE "/" "_" key ${name})
    get_property(filter DIRECTORY PROPERTY AVP_UNIT_FILTER_${key})
    get_property(cost DIRECTORY PROPERTY AVP_UNIT_COST_${key})
    add_test(NAME ${name} COMMAND ${target} --gtest_filter=${filter})
    avp_test_properties(${name} "unit" "${cost}")
  endforeach()
endfunction()

# avp_script_test(stage/foo_test COMMAND prog args... [LABELS unit] [COST seconds] [TIMEOUT s])
#   A test that is a script (shell, Python, Node) over the binaries; the same labels and rules.
function(avp_script_test name)
  cmake_parse_arguments(ARG "" "COST;TIMEOUT" "COMMAND;LABELS" ${ARGN})
  avp_test_labels_or_return()
  add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  avp_test_properties(${name} "${ARG_LABELS}" "${ARG_COST}")
  if(ARG_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

# avp_fuzzer(stage/foo_fuzz SOURCES foo_fuzz.cpp DEPS lib ...)
#   A libFuzzer harness (AVP_FUZZ builds only: clang, the libraries compiled with
#   -fsanitize=fuzzer-no-link beside ASan and UBSan). Its seeds are testdata/fuzz/foo/ in the
#   stage's folder (small files made for the purpose, in the repository) and its regressions
#   testdata/fuzz/foo-regressions/ (every input a fuzzer ever found, fixed). The CTest test
#   stage/foo_fuzz (label "fuzz") runs each seed and regression once; scripts/fuzz mutates them
#   for a while. The executable is build/fuzz/fuzzers/foo_fuzz.
function(avp_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT AVP_FUZZ)
    return()
  endif()
  get_filename_component(harness ${name} NAME)
  string(REGEX REPLACE "_fuzz$" "" stem ${harness})
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/testdata/fuzz/${stem})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/testdata/fuzz/${stem}-regressions)
  if(NOT IS_DIRECTORY ${seeds})
    message(FATAL_ERROR "avp_fuzzer(${name}): no seed folder ${seeds}")
  endif()
  add_executable(${harness} ${ARG_SOURCES})
  target_link_libraries(${harness} PRIVATE ${ARG_DEPS} avpuppet_fuzz_support)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${harness} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzzers)
  add_dependencies(avp_fuzzers ${harness})
  set(inputs ${seeds})
  if(IS_DIRECTORY ${regressions})
    list(APPEND inputs ${regressions})
  endif()
  # -runs=0: each input of the folders once, no mutation.
  add_test(NAME ${name} COMMAND ${harness} -runs=0 ${inputs})
  set_tests_properties(${name} PROPERTIES LABELS fuzz
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
  # For scripts/fuzz: fuzzers/fuzzers.txt, a line "harness seeds regressions" each (written at
  # the end of the configure, avp_write_fuzzer_list).
  set_property(GLOBAL APPEND PROPERTY AVP_FUZZERS "${harness} ${seeds} ${regressions}")
endfunction()

function(avp_write_fuzzer_list)
  get_property(fuzzers GLOBAL PROPERTY AVP_FUZZERS)
  list(JOIN fuzzers "\n" text)
  file(WRITE ${PROJECT_BINARY_DIR}/fuzzers/fuzzers.txt "${text}\n")
endfunction()
