avp_library(articulatory
            SOURCES head_pose.cpp articulatory_model.cpp model_file.cpp params_table.cpp
                    calibration.cpp
            DEPS avpuppet::core avpuppet::io avpuppet::tracking avpuppet::appearance Eigen3::Eigen
            PRIVATE_DEPS nlohmann_json::nlohmann_json)
avp_library(articulatory_testing SOURCES testing/synthetic_face.cpp DEPS avpuppet::articulatory)

avp_test(articulatory/head_pose_test SOURCES head_pose_test.cpp DEPS avpuppet::articulatory)
avp_test(articulatory/articulatory_model_test SOURCES articulatory_model_test.cpp
         DEPS avpuppet::articulatory_testing)
avp_test(articulatory/model_file_test SOURCES model_file_test.cpp
         DEPS avpuppet::articulatory_testing)
avp_test(articulatory/params_table_test SOURCES params_table_test.cpp
         DEPS avpuppet::articulatory_testing)
avp_test(articulatory/grid_model_test SOURCES grid_model_test.cpp
         DEPS avpuppet::articulatory avpuppet::eval LABELS data COST 7)
