# EGL (libglvnd's libEGL, with Mesa's vendor library behind it) and OSMesa are linked
# directly; the renderer takes every gl* function from the context's own GetProcAddress, so
# it links no libGL. GL/glcorearb.h (libgl-dev) supplies the function pointer types.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(AVP_OSMESA REQUIRED IMPORTED_TARGET osmesa)

avp_library(render
            SOURCES renderer.cpp primitives.cpp gl_api.cpp egl_context.cpp osmesa_context.cpp fxaa.cpp
            DEPS avpuppet::core
            PRIVATE_DEPS Eigen3::Eigen PkgConfig::AVP_EGL PkgConfig::AVP_OSMESA)

avp_test(render/renderer_test SOURCES renderer_test.cpp DEPS avpuppet::render)
avp_test(render/fxaa_test SOURCES fxaa_test.cpp DEPS avpuppet::render)
# The same tests with EGL hidden (libglvnd finds no vendor library): `auto` must fall back to
# OSMesa, and `egl` must fail with a clear message (see AutoPrefersEglAndFallsBackToOsmesa).
if(AVP_TEST_GROUPS)
  avp_gtest_filter(renderer_filter renderer_test.cpp)
  set(renderer_tests render_unit_tests --gtest_filter=${renderer_filter})
else()
  set(renderer_tests render_renderer_test)
endif()
avp_script_test(render/renderer_test_without_egl COMMAND ${renderer_tests})
if(TEST render/renderer_test_without_egl)  # a unit test: not in a build without them
  set_property(TEST render/renderer_test_without_egl APPEND PROPERTY ENVIRONMENT
    "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json;AVP_RENDER_TEST_WITHOUT_EGL=1")
endif()

# Frames per second of each backend on a deforming 15k-triangle mesh: not a test.
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE avpuppet::render)
if(AVP_SANITIZE)
  set_target_properties(render_bench PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
