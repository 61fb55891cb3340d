avp_library(avatar SOURCES head.cpp controls.cpp face_mapping.cpp gltf_avatar.cpp landmark_retarget.cpp
                    face_paint.cpp mouth_shade.cpp likeness.cpp
            DEPS avpuppet::core avpuppet::render avpuppet::articulatory avpuppet::appearance
                 avpuppet::gltf
            PRIVATE_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen)
avp_test(avatar/head_test SOURCES head_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/controls_test SOURCES controls_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/landmark_retarget_test SOURCES landmark_retarget_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/gltf_avatar_test SOURCES gltf_avatar_test.cpp DEPS avpuppet::avatar
         nlohmann_json::nlohmann_json)
avp_test(avatar/face_paint_test SOURCES face_paint_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/mouth_shade_test SOURCES mouth_shade_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/face_mapping_test SOURCES face_mapping_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/likeness_data_test SOURCES likeness_data_test.cpp DEPS avpuppet::avatar LABELS data)
avp_test(avatar/closed_rest_data_test SOURCES closed_rest_data_test.cpp
         DEPS avpuppet::avatar avpuppet::pipeline avpuppet::eval avpuppet::io LABELS data COST 2)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(avatar/mapping_json_fuzz SOURCES mapping_json_fuzz.cpp DEPS avpuppet::avatar)
