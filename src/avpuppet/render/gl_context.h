// Internal to avpuppet::render: an OpenGL 3.3 core-profile context without a window, behind one
// small interface so that the renderer does not care whether EGL or OSMesa made it.
//
// Neither backend gives the context a usable default framebuffer: the renderer draws into its
// own framebuffer objects.
#pragma once

#include <memory>
#include <string>

namespace avp::render {

// The address of a GL entry point in this context's implementation, or null.
using GlProc = void (*)();

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Binds the context to the calling thread. Throws std::runtime_error on failure.
  virtual void MakeCurrent() = 0;
  // Unbinds whatever context of this backend is current on the calling thread.
  virtual void Release() = 0;
  // Any GL function, core or extension, of this context's implementation. Call with the
  // context current; the pointer stays valid for the context's lifetime.
  virtual GlProc GetProcAddress(const char* name) const = 0;
  // "egl" or "osmesa".
  virtual const std::string& backend() const = 0;
};

// An EGL context on Mesa's surfaceless platform (EGL_MESA_platform_surfaceless), no surface,
// made current. Throws std::runtime_error naming the EGL call that failed.
std::unique_ptr<GlContext> CreateEglContext();

// An OSMesa context (OSMesaCreateContextAttribs, core profile), made current on a 1x1 buffer
// that nothing draws into. Throws std::runtime_error naming the step that failed.
std::unique_ptr<GlContext> CreateOsMesaContext();

}  // namespace avp::render
