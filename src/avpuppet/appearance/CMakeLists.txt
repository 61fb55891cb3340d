avp_library(appearance
            SOURCES features.cpp dct.cpp eyelids.cpp frame_selection.cpp linear_map.cpp
                    mouth_interior.cpp selection_file.cpp appearance_model.cpp select_job.cpp
            DEPS avpuppet::core avpuppet::video avpuppet::tracking Eigen3::Eigen
            PRIVATE_DEPS nlohmann_json::nlohmann_json)

avp_test(appearance/lips_tal_test SOURCES lips_tal_test.cpp DEPS avpuppet::appearance avpuppet::io
         LABELS data)
avp_test(appearance/dct_test SOURCES dct_test.cpp DEPS avpuppet::appearance)
avp_test(appearance/mouth_interior_test SOURCES mouth_interior_test.cpp DEPS avpuppet::appearance)
avp_test(appearance/features_test SOURCES features_test.cpp DEPS avpuppet::appearance)
avp_test(appearance/frame_selection_test SOURCES frame_selection_test.cpp DEPS avpuppet::appearance)
avp_test(appearance/linear_map_test SOURCES linear_map_test.cpp DEPS avpuppet::appearance)
avp_test(appearance/appearance_model_test SOURCES appearance_model_test.cpp DEPS avpuppet::appearance
         COST 9)
avp_test(appearance/eyelid_data_test SOURCES eyelid_data_test.cpp DEPS avpuppet::appearance avpuppet::io
         LABELS data COST 12)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(appearance/selection_json_fuzz SOURCES selection_json_fuzz.cpp DEPS avpuppet::appearance)
avp_fuzzer(appearance/annotations_json_fuzz SOURCES annotations_json_fuzz.cpp DEPS avpuppet::appearance)
