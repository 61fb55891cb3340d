# The pieces both cpp-httplib servers (annotate, experiment) share: JSON replies and errors,
# content types, JSON bodies, binding, serving and stopping, and the loopback Host check. Its own
# small target because core must not depend on cpp-httplib, and only the two servers need it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_HTTP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

avp_library(http SOURCES http_server.cpp
            DEPS avpuppet::core nlohmann_json::nlohmann_json PkgConfig::AVP_HTTP_HTTPLIB)
