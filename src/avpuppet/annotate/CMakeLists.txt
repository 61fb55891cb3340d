# cpp-httplib: Debian builds it as a shared library; its pkg-config file carries the
# CPPHTTPLIB_*_SUPPORT defines the library was built with, which the header must see too (they
# change its classes' layout).
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The page is a plain .html file (readable and editable as such) compiled in as a string, so
# the binary serves it with nothing beside it. CMake re-runs when the page changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/annotation_page.html)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/annotation_page.html AVP_ANNOTATION_PAGE)
configure_file(annotation_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/annotation_page.cpp @ONLY)

avp_library(annotate
            SOURCES annotation_server.cpp annotation_api.cpp avatar_view.cpp
                    ${CMAKE_CURRENT_BINARY_DIR}/annotation_page.cpp
            DEPS avpuppet::appearance avpuppet::puppet avpuppet::avatar avpuppet::render
                 avpuppet::video
            PRIVATE_DEPS PkgConfig::AVP_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

# A small synthetic selection folder (two eye items, two mouth items) for the tests, so they
# need no video or landmark model.
add_executable(annotate_fixture annotate_fixture.cpp testing/fixture_selection.cpp)
target_link_libraries(annotate_fixture PRIVATE avpuppet::annotate)

avp_test(annotate/annotation_api_test SOURCES annotation_api_test.cpp
         DEPS avpuppet::annotate nlohmann_json::nlohmann_json)
avp_test(annotate/annotation_server_test
         SOURCES annotation_server_test.cpp testing/fixture_selection.cpp
         DEPS avpuppet::annotate PkgConfig::AVP_HTTPLIB nlohmann_json::nlohmann_json)

# The page in a real headless browser (Debian's chromium driven by playwright-core from
# node_modules). Fails, not skips, when either is missing: run scripts/setup.
add_test(NAME annotate/annotate_browser_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/annotate_browser_test.sh
                 $<TARGET_FILE:avpuppet> $<TARGET_FILE:annotate_fixture> ${PROJECT_SOURCE_DIR})
set_tests_properties(annotate/annotate_browser_test PROPERTIES LABELS unit TIMEOUT 180)
