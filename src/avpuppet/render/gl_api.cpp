#include "avpuppet/render/gl_api.h"

#include <stdexcept>
#include <string>

namespace avp::render {

void GlApi::Load(const GlContext& context) {
#define AVP_GL_LOAD(type, name)                                                       \
  name = reinterpret_cast<type>(context.GetProcAddress("gl" #name));                  \
  if (name == nullptr) {                                                              \
    throw std::runtime_error(context.backend() + ": no OpenGL entry point gl" #name); \
  }
  AVP_GL_FUNCTIONS(AVP_GL_LOAD)
#undef AVP_GL_LOAD
}

}  // namespace avp::render
