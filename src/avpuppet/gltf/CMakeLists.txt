# tinygltf (Debian's libtinygltf-dev header, compiled here once: tinygltf_impl.cpp) parses; stb
# (libstb-dev's shared library) decodes the base-colour images.
find_path(AVP_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED DOC "libtinygltf-dev (scripts/setup)")
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_STB REQUIRED IMPORTED_TARGET stb)

avp_library(gltf
            SOURCES avatar_asset.cpp gltf_loader.cpp morph.cpp mesh_topology.cpp vrm.cpp image_decode.cpp tinygltf_impl.cpp
                    identity.cpp
            DEPS avpuppet::core
            PRIVATE_DEPS nlohmann_json::nlohmann_json PkgConfig::AVP_STB)
# Every file including tiny_gltf.h must see the same TinyGLTF class: no stb in tinygltf.
target_compile_definitions(avpuppet_gltf PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)

avp_test(gltf/gltf_loader_test SOURCES gltf_loader_test.cpp DEPS avpuppet::gltf PkgConfig::AVP_STB
         nlohmann_json::nlohmann_json)
avp_test(gltf/gltf_errors_test SOURCES gltf_errors_test.cpp DEPS avpuppet::gltf
         nlohmann_json::nlohmann_json)
avp_test(gltf/morph_test SOURCES morph_test.cpp DEPS avpuppet::gltf nlohmann_json::nlohmann_json)
avp_test(gltf/mesh_topology_test SOURCES mesh_topology_test.cpp DEPS avpuppet::gltf)
avp_test(gltf/identity_test SOURCES identity_test.cpp DEPS avpuppet::gltf nlohmann_json::nlohmann_json)
avp_test(gltf/ict_face_data_test SOURCES ict_face_data_test.cpp DEPS avpuppet::gltf LABELS data)

# Milliseconds per CPU morph of the ICT head, a few targets and all 53: not a test.
add_executable(gltf_morph_bench morph_bench.cpp)
target_link_libraries(gltf_morph_bench PRIVATE avpuppet::gltf)
if(AVP_SANITIZE)
  set_target_properties(gltf_morph_bench PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(gltf/gltf_fuzz SOURCES gltf_fuzz.cpp DEPS avpuppet::gltf)
