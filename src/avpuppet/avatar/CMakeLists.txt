avp_library(avatar SOURCES head.cpp controls.cpp gltf_avatar.cpp
            DEPS avpuppet::core avpuppet::render avpuppet::articulatory avpuppet::gltf
            PRIVATE_DEPS nlohmann_json::nlohmann_json)
avp_test(avatar/head_test SOURCES head_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/controls_test SOURCES controls_test.cpp DEPS avpuppet::avatar)
avp_test(avatar/gltf_avatar_test SOURCES gltf_avatar_test.cpp DEPS avpuppet::avatar
         nlohmann_json::nlohmann_json)
