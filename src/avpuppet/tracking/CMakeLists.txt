avp_library(tracking SOURCES face_tracker.cpp track_video.cpp
            DEPS avpuppet::core avpuppet::detection avpuppet::landmarks avpuppet::video)
avp_test(tracking/face_tracker_test SOURCES face_tracker_test.cpp DEPS avpuppet::tracking)
avp_test(tracking/track_video_test SOURCES track_video_test.cpp
         DEPS avpuppet::tracking avpuppet::io LABELS data COST 8)
avp_test(tracking/track_video_errors_test SOURCES track_video_errors_test.cpp DEPS avpuppet::tracking)
avp_test(tracking/face_tracker_data_test SOURCES face_tracker_data_test.cpp
         DEPS avpuppet::tracking LABELS data asan COST 6)
