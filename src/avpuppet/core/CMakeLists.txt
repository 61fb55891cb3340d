avp_library(core SOURCES geometry.cpp data_dir.cpp atomic_file.cpp statistics.cpp json_fields.cpp paths.cpp
            conditions.cpp cache_dir.cpp utc_time.cpp temporaries.cpp
            DEPS nlohmann_json::nlohmann_json)
# main() of every test executable (avp_test): GoogleTest's, with skips reported as skips.
add_library(avpuppet_gtest_main STATIC testing/gtest_main.cpp)
target_link_libraries(avpuppet_gtest_main PUBLIC avpuppet::core GTest::gtest)
# GoogleTest's header, precompiled once here and reused by every test executable (avp_test),
# where AVP_TEST_PCH asks for it.
if(AVP_TEST_PCH)
  target_precompile_headers(avpuppet_gtest_main PRIVATE <gtest/gtest.h>)
endif()
# What every libFuzzer harness (avp_fuzzer) shares.
if(AVP_FUZZ)
  add_library(avpuppet_fuzz_support STATIC testing/fuzz_input.cpp)
  target_link_libraries(avpuppet_fuzz_support PUBLIC avpuppet::core)
endif()
avp_test(core/geometry_test SOURCES geometry_test.cpp DEPS avpuppet::core)
avp_test(core/face_controls_test SOURCES face_controls_test.cpp DEPS avpuppet::core)
avp_test(core/face_state_test SOURCES face_state_test.cpp DEPS avpuppet::core)
avp_test(core/atomic_file_test SOURCES atomic_file_test.cpp DEPS avpuppet::core)
avp_test(core/temporaries_test SOURCES temporaries_test.cpp DEPS avpuppet::core)

