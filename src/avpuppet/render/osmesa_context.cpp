// Kept apart from the renderer: GL/osmesa.h pulls in the compatibility GL/gl.h, which clashes
// with the core-profile GL/glcorearb.h the renderer is written against.
#include <GL/osmesa.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include "avpuppet/render/gl_context.h"

namespace avp::render {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() {
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              0,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context_ == nullptr) {
      throw std::runtime_error("osmesa: OSMesaCreateContextAttribs(OpenGL 3.3 core) failed");
    }
    try {
      MakeCurrent();
    } catch (...) {
      OSMesaDestroyContext(context_);
      throw;
    }
  }

  ~OsMesaContext() override {
    if (OSMesaGetCurrentContext() == context_) Release();
    OSMesaDestroyContext(context_);
  }

  void MakeCurrent() override {
    // OSMesa insists on a colour buffer for the default framebuffer; the renderer draws into
    // its own framebuffer objects, so one pixel is enough.
    if (OSMesaMakeCurrent(context_, default_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1) != GL_TRUE) {
      throw std::runtime_error("osmesa: OSMesaMakeCurrent failed");
    }
  }

  void Release() override { OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }

  GlProc GetProcAddress(const char* name) const override {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
  }

  const std::string& backend() const override { return backend_; }

 private:
  OSMesaContext context_ = nullptr;
  std::array<unsigned char, 4> default_buffer_{};
  std::string backend_ = "osmesa";
};

}  // namespace

std::unique_ptr<GlContext> CreateOsMesaContext() { return std::make_unique<OsMesaContext>(); }

}  // namespace avp::render
