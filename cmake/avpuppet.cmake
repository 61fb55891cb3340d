# avp_library(NAME SOURCES a.cpp ... DEPS lib ...)
#   One static library per pipeline stage: target avpuppet_<NAME>, alias avpuppet::<NAME>.
function(avp_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(avpuppet_${name} STATIC ${ARG_SOURCES})
  add_library(avpuppet::${name} ALIAS avpuppet_${name})
  target_include_directories(avpuppet_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(avpuppet_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# avp_test(stage/foo_test SOURCES foo_test.cpp DEPS lib ... [LABELS data])
#   A GoogleTest executable registered with CTest as stage/foo_test. Tests that read
#   ../shared/data carry the label "data"; the rest carry "unit". The sanitizer preset runs
#   "unit" and "asan": give the label "asan" to the few short data tests that reach code the
#   unit tests cannot (dlib models, real decoding).
function(avp_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  string(REPLACE "/" "_" target ${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${target})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}"
    ENVIRONMENT "AVP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
