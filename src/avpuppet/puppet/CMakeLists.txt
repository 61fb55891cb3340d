avp_library(puppet SOURCES avatar_scene.cpp avatar_rig.cpp framing.cpp gltf_scene.cpp
                    render_job.cpp puppet_bench.cpp
            DEPS avpuppet::core avpuppet::avatar avpuppet::render avpuppet::articulatory
                 avpuppet::video
            PRIVATE_DEPS avpuppet::pipeline avpuppet::tracking)
avp_test(puppet/avatar_render_test SOURCES avatar_render_test.cpp DEPS avpuppet::puppet)
avp_test(puppet/render_job_test SOURCES render_job_test.cpp DEPS avpuppet::puppet)
avp_test(puppet/avatar_rig_test SOURCES avatar_rig_test.cpp DEPS avpuppet::puppet
         nlohmann_json::nlohmann_json)
avp_test(puppet/framing_test SOURCES framing_test.cpp DEPS avpuppet::puppet)
avp_test(puppet/puppet_data_test SOURCES puppet_data_test.cpp DEPS avpuppet::puppet LABELS data)
avp_test(puppet/puppet_ict_data_test SOURCES puppet_ict_data_test.cpp
         DEPS avpuppet::puppet avpuppet::pipeline avpuppet::io LABELS data COST 22)
avp_test(puppet/head_pose_data_test SOURCES head_pose_data_test.cpp
         DEPS avpuppet::puppet avpuppet::tracking avpuppet::video LABELS data COST 8)
avp_test(puppet/gltf_render_data_test SOURCES gltf_render_data_test.cpp
         DEPS avpuppet::puppet avpuppet::tracking avpuppet::video LABELS data)

# Milliseconds per frame of a glTF avatar (the ICT head) beside the built-in head: not a test.
add_executable(gltf_render_bench gltf_render_bench.cpp)
target_link_libraries(gltf_render_bench PRIVATE avpuppet::puppet)
if(AVP_SANITIZE)
  set_target_properties(gltf_render_bench PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
