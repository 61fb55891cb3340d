# cpp-httplib: Debian builds it as a shared library; its pkg-config file carries the
# CPPHTTPLIB_*_SUPPORT defines the library was built with, which the header must see too (they
# change its classes' layout).
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The pages are plain .html files (readable and editable as such) compiled in as strings, so
# the binary serves them with nothing beside it. CMake re-runs when a page changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/annotation_page.html
             ${CMAKE_CURRENT_SOURCE_DIR}/landmark_page.html)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/annotation_page.html AVP_ANNOTATION_PAGE)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/landmark_page.html AVP_LANDMARK_PAGE)
configure_file(annotation_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/annotation_page.cpp @ONLY)

avp_library(annotate
            SOURCES annotation_server.cpp annotation_api.cpp landmark_api.cpp avatar_view.cpp
                    ${CMAKE_CURRENT_BINARY_DIR}/annotation_page.cpp
            DEPS avpuppet::appearance avpuppet::personal avpuppet::puppet avpuppet::avatar avpuppet::render
                 avpuppet::video avpuppet::http
            PRIVATE_DEPS PkgConfig::AVP_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

# A small synthetic selection folder (two eye items, two mouth items) and landmark review folder
# (three drawn faces) for the tests, so they need no video or landmark model.
avp_library(annotate_testing SOURCES testing/fixture_selection.cpp testing/fixture_review.cpp
            DEPS avpuppet::annotate avpuppet::articulatory_testing)
add_executable(annotate_fixture annotate_fixture.cpp)
if(AVP_SANITIZE)  # only the browser test uses it
  set_target_properties(annotate_fixture PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
target_link_libraries(annotate_fixture PRIVATE avpuppet::annotate_testing)

avp_test(annotate/annotation_api_test SOURCES annotation_api_test.cpp
         DEPS avpuppet::annotate nlohmann_json::nlohmann_json)
avp_test(annotate/landmark_api_test SOURCES landmark_api_test.cpp
         DEPS avpuppet::annotate_testing nlohmann_json::nlohmann_json)
avp_test(annotate/annotation_server_test SOURCES annotation_server_test.cpp
         DEPS avpuppet::annotate_testing PkgConfig::AVP_HTTPLIB nlohmann_json::nlohmann_json)

# The page in a real headless browser (Debian's chromium driven by playwright-core from
# node_modules). Fails, not skips, when either is missing: run scripts/setup.
avp_script_test(annotate/annotate_browser_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/annotate_browser_test.sh
                        $<TARGET_FILE:avpuppet> $<TARGET_FILE:annotate_fixture> ${PROJECT_SOURCE_DIR}
                LABELS unit browser COST 12 TIMEOUT 180)
