avp_library(landmarks SOURCES ert_model.cpp landmark_tracker.cpp
            DEPS avpuppet::core PRIVATE_DEPS dlib::dlib)
avp_test(landmarks/ert_model_test SOURCES ert_model_test.cpp
         DEPS avpuppet::landmarks avpuppet::detection avpuppet::io avpuppet::video
         LABELS data asan)
