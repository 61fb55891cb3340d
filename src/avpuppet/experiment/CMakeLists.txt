# The identification experiment (issue 7): design, database, web server and its page.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_EXPERIMENT_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The page is a plain .html file compiled in as a string (as annotate's page), with the npm
# packages it runs on (jsPsych): experiment_page.cpp, made from node_modules.
include(${CMAKE_CURRENT_SOURCE_DIR}/page_assets.cmake)

avp_library(experiment
            SOURCES manifest.cpp design.cpp headphone_screen.cpp experiment_db.cpp answers_csv.cpp
                    experiment_server.cpp page_text.cpp class_load.cpp placeholder_manifest.cpp server_bench.cpp
                    ${CMAKE_CURRENT_BINARY_DIR}/experiment_page.cpp
            DEPS avpuppet::core avpuppet::io avpuppet::http avpuppet::sql
            PRIVATE_DEPS PkgConfig::AVP_EXPERIMENT_HTTPLIB
                         nlohmann_json::nlohmann_json Threads::Threads)

avp_test(experiment/design_test SOURCES design_test.cpp
         DEPS avpuppet::experiment)
avp_test(experiment/headphone_screen_test SOURCES headphone_screen_test.cpp
         DEPS avpuppet::experiment)
avp_test(experiment/experiment_db_test SOURCES experiment_db_test.cpp
         DEPS avpuppet::experiment)
avp_test(experiment/experiment_server_test SOURCES experiment_server_test.cpp
         DEPS avpuppet::experiment PkgConfig::AVP_EXPERIMENT_HTTPLIB
              nlohmann_json::nlohmann_json Threads::Threads)

# A whole session in a real headless browser (Debian's chromium driven by playwright-core from
# node_modules), with a reload and a SIGKILL of the server. Fails, not skips, when chromium,
# ffmpeg or node_modules are missing: run scripts/setup.
avp_script_test(experiment/experiment_browser_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiment_browser_test.sh
                        $<TARGET_FILE:avpuppet> ${PROJECT_SOURCE_DIR}
                LABELS unit browser COST 40 TIMEOUT 400)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(experiment/manifest_fuzz SOURCES manifest_fuzz.cpp DEPS avpuppet::experiment)
