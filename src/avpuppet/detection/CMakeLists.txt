avp_library(detection SOURCES face_detector.cpp face_verifier.cpp
            DEPS avpuppet::core avpuppet::video dlib::dlib opencv_core opencv_imgproc opencv_objdetect)
avp_test(detection/face_detector_test SOURCES face_detector_test.cpp
         DEPS avpuppet::detection avpuppet::io LABELS data COST 16)
avp_test(detection/face_choice_test SOURCES face_choice_test.cpp DEPS avpuppet::detection)
avp_test(detection/detector_cache_test SOURCES detector_cache_test.cpp DEPS avpuppet::detection)
