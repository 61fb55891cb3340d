#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "avpuppet/render/gl_context.h"

namespace avp::render {
namespace {

std::string EglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default:
      return "EGL error " + std::to_string(error);
  }
}

[[noreturn]] void ThrowEgl(const std::string& what) {
  throw std::runtime_error("egl: " + what + " failed (" + EglErrorName(eglGetError()) + ")");
}

bool HasExtension(const char* extensions, const char* name) {
  if (extensions == nullptr) return false;
  const std::size_t length = std::strlen(name);
  for (const char* p = extensions; (p = std::strstr(p, name)) != nullptr; p += length) {
    const bool starts = p == extensions || p[-1] == ' ';
    const bool ends = p[length] == ' ' || p[length] == '\0';
    if (starts && ends) return true;
  }
  return false;
}

// The surfaceless display, initialised on first use and never terminated. eglGetPlatformDisplay
// hands out one EGLDisplay per platform and process, and eglTerminate on it would destroy every
// other Renderer's context too; terminating when the last Renderer goes would work, but then
// the next Renderer loads the driver again (tens of milliseconds), and Mesa 22 leaks a little
// memory on each eglTerminate. The display's resources go with the process.
class SurfacelessDisplay {
 public:
  // Thread-safe; throws std::runtime_error if the display cannot be initialised (and tries
  // again on the next call).
  static EGLDisplay Get() {
    static const SurfacelessDisplay display;
    return display.display_;
  }

 private:
  SurfacelessDisplay() {
    const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!HasExtension(client_extensions, "EGL_MESA_platform_surfaceless")) {
      throw std::runtime_error(
          "egl: no EGL_MESA_platform_surfaceless (is libegl-mesa0 installed?)");
    }
    const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) {
      throw std::runtime_error("egl: no eglGetPlatformDisplayEXT");
    }
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) ThrowEgl("eglGetPlatformDisplayEXT(surfaceless)");
    EGLint major = 0;
    EGLint minor = 0;
    if (eglInitialize(display_, &major, &minor) != EGL_TRUE) ThrowEgl("eglInitialize(surfaceless)");
    const char* extensions = eglQueryString(display_, EGL_EXTENSIONS);
    for (const char* required :
         {"EGL_KHR_create_context", "EGL_KHR_surfaceless_context", "EGL_KHR_no_config_context"}) {
      if (!HasExtension(extensions, required)) {
        eglTerminate(display_);
        throw std::runtime_error(std::string("egl: the surfaceless display lacks ") + required);
      }
    }
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
};

class EglContext final : public GlContext {
 public:
  EglContext() : display_(SurfacelessDisplay::Get()) {
    // eglBindAPI is per thread; it picks the API of the context we create here, and of the
    // context that eglMakeCurrent(EGL_NO_CONTEXT) releases (see Release()).
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) ThrowEgl("eglBindAPI(EGL_OPENGL_API)");
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION_KHR,
                                 3,
                                 EGL_CONTEXT_MINOR_VERSION_KHR,
                                 3,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK_KHR,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT_KHR,
                                 EGL_NONE};
    // No config: nothing is ever drawn to an EGL surface (EGL_KHR_no_config_context).
    context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
    if (context_ == EGL_NO_CONTEXT) ThrowEgl("eglCreateContext(OpenGL 3.3 core)");
    try {
      MakeCurrent();
    } catch (...) {
      eglDestroyContext(display_, context_);
      throw;
    }
  }

  ~EglContext() override {
    if (eglGetCurrentContext() == context_) Release();
    eglDestroyContext(display_, context_);
  }

  void MakeCurrent() override {
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) ThrowEgl("eglBindAPI(EGL_OPENGL_API)");
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
      ThrowEgl("eglMakeCurrent");
    }
  }

  void Release() override {
    eglBindAPI(EGL_OPENGL_API);
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }

  GlProc GetProcAddress(const char* name) const override {
    return reinterpret_cast<GlProc>(eglGetProcAddress(name));
  }

  const std::string& backend() const override { return backend_; }

 private:
  EGLDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string backend_ = "egl";
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext() { return std::make_unique<EglContext>(); }

}  // namespace avp::render
