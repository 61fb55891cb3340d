avp_library(personal SOURCES personal_tracker.cpp
            DEPS avpuppet::tracking avpuppet::landmarks avpuppet::articulatory
            PRIVATE_DEPS dlib::dlib)
avp_test(personal/personal_tracker_data_test SOURCES personal_tracker_data_test.cpp
         DEPS avpuppet::personal avpuppet::eval LABELS data)
