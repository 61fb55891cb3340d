avp_library(landmarks SOURCES ert_model.cpp landmark_tracker.cpp asm_model.cpp
            DEPS avpuppet::core Eigen3::Eigen PRIVATE_DEPS avpuppet::video dlib::dlib)
avp_test(landmarks/ert_model_test SOURCES ert_model_test.cpp
         DEPS avpuppet::landmarks avpuppet::detection avpuppet::io avpuppet::video
         LABELS data asan COST 14)
avp_test(landmarks/asm_model_test SOURCES asm_model_test.cpp
         DEPS avpuppet::landmarks avpuppet::io avpuppet::video LABELS data COST 4)
# Loading the default landmark model (libdlib-data, installed by scripts/setup) and its cache.
avp_test(landmarks/ert_model_load_test SOURCES ert_model_load_test.cpp DEPS avpuppet::landmarks)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(landmarks/asm_model_fuzz SOURCES asm_model_fuzz.cpp DEPS avpuppet::landmarks)
