avp_library(core SOURCES geometry.cpp data_dir.cpp atomic_file.cpp statistics.cpp json_fields.cpp paths.cpp
            conditions.cpp
            DEPS nlohmann_json::nlohmann_json)
avp_test(core/geometry_test SOURCES geometry_test.cpp DEPS avpuppet::core)
