avp_library(personal SOURCES speaker_frames.cpp personal_tracker.cpp landmark_review.cpp review_job.cpp
            DEPS avpuppet::tracking avpuppet::landmarks avpuppet::articulatory avpuppet::appearance
                 avpuppet::video
            PRIVATE_DEPS dlib::dlib)
avp_test(personal/personal_tracker_data_test SOURCES personal_tracker_data_test.cpp
         DEPS avpuppet::personal avpuppet::eval LABELS data COST 15)
avp_test(personal/personal_tracker_test SOURCES personal_tracker_test.cpp
         DEPS avpuppet::personal avpuppet::articulatory_testing)
avp_test(personal/landmark_review_test SOURCES landmark_review_test.cpp DEPS avpuppet::personal)
avp_test(personal/landmark_corrections_data_test SOURCES landmark_corrections_data_test.cpp
         DEPS avpuppet::personal avpuppet::io LABELS data COST 13)
