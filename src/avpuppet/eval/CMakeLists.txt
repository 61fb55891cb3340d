avp_library(eval SOURCES landmark_eval.cpp detector_calibration.cpp track_bench.cpp closure_eval.cpp params_bench.cpp
                 tracker_comparison.cpp
            DEPS avpuppet::core avpuppet::tracking avpuppet::io avpuppet::video avpuppet::articulatory
                 avpuppet::appearance
            PRIVATE_DEPS dlib::dlib)
avp_test(eval/landmark_eval_test SOURCES landmark_eval_test.cpp DEPS avpuppet::eval LABELS data COST 8)
avp_test(eval/track_bench_test SOURCES track_bench_test.cpp DEPS avpuppet::eval LABELS data COST 6)
avp_test(eval/track_agreement_test SOURCES track_agreement_test.cpp DEPS avpuppet::eval)
avp_test(eval/landmark_summary_test SOURCES landmark_summary_test.cpp DEPS avpuppet::eval)
avp_test(eval/closure_eval_test SOURCES closure_eval_test.cpp DEPS avpuppet::eval avpuppet::articulatory_testing)
