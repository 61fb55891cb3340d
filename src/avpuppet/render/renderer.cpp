#include "avpuppet/render/renderer.h"

#include <malloc.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "avpuppet/render/gl_api.h"
#include "avpuppet/render/gl_context.h"

namespace avp::render {
namespace {

constexpr int kMaxImageSide = 16384;
// Buffers of a mesh that has not been drawn for this many renders are freed: meshes are keyed
// by address, and a caller that makes new meshes would otherwise grow the cache for ever.
constexpr long kEvictAfterRenders = 60;

// Both shaders are compiled with UNIFORM_COLOR defined too, for meshes whose vertices all have
// one colour (every part of the ICT head): the colour then comes from a uniform, not a varying,
// which saves llvmpipe the set-up and interpolation of four of ten inputs per triangle and pixel.
constexpr char kShaderVersion[] = "#version 330 core\n";
constexpr char kVertexShader[] = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;

uniform mat4 u_clip_from_world;
uniform mat4 u_world_from_model;
uniform mat3 u_normal_world_from_model;
uniform float u_opacity;
uniform vec4 u_base_color;  // linear RGBA, multiplies the vertex colour
uniform vec4 u_clip_plane;  // model frame; kept where dot >= 0 (GL_CLIP_DISTANCE0 enabled)

out vec3 v_position_world;
out vec3 v_normal_world;
#ifndef UNIFORM_COLOR
out vec4 v_color;
#endif

void main() {
  vec4 position_world = u_world_from_model * vec4(a_position, 1.0);
  v_position_world = position_world.xyz;
  v_normal_world = u_normal_world_from_model * a_normal;
#ifndef UNIFORM_COLOR
  v_color = a_color * u_base_color;
  v_color.a *= u_opacity;
#endif
  gl_Position = u_clip_from_world * position_world;
  gl_ClipDistance[0] = dot(u_clip_plane, vec4(a_position, 1.0));
}
)";

// Blinn-Phong per fragment, both sides lit, in linear light; the result is sRGB-encoded here
// rather than by an sRGB framebuffer (see CreateFramebuffers). Compiled twice: with ALPHA_MASK
// defined for DrawItem::alpha_cutoff items, so that the other items' shader has no discard
// (a discard makes llvmpipe test depth after shading instead of before).
constexpr char kFragmentShader[] = R"(
in vec3 v_position_world;
in vec3 v_normal_world;
#ifdef UNIFORM_COLOR
uniform vec4 u_color;  // the vertex colour times the base colour, alpha times the opacity
#define v_color u_color
#else
in vec4 v_color;
#endif

uniform vec3 u_eye_world;
uniform vec3 u_to_light_world;  // unit length
uniform float u_ambient;
uniform float u_diffuse;
uniform float u_specular;
uniform float u_shininess;
uniform float u_alpha_cutoff;

out vec4 frag_color;

void main() {
#ifdef ALPHA_MASK
  if (v_color.a < u_alpha_cutoff) discard;
#endif
  vec3 to_eye = normalize(u_eye_world - v_position_world);
  float normal_length = length(v_normal_world);
  vec3 n = normal_length > 1e-12 ? v_normal_world / normal_length : to_eye;
  if (!gl_FrontFacing) n = -n;
  float n_dot_l = max(dot(n, u_to_light_world), 0.0);
  vec3 half_vector = normalize(u_to_light_world + to_eye);
  float highlight = n_dot_l > 0.0 ? pow(max(dot(n, half_vector), 0.0), u_shininess) : 0.0;
  vec3 lit = v_color.rgb * (u_ambient + u_diffuse * n_dot_l) + vec3(u_specular * highlight);
  lit = clamp(lit, 0.0, 1.0);
  // sRGB's 1.055 x^(1/2.4) - 0.055 from three square roots (x^1/2, x^1/4, x^1/8) instead of
  // three pow()s: a minimax fit over (0.0031308, 1], within 0.06 of an 8-bit level (3 % of the
  // values round to the next level). llvmpipe draws the ICT head about 18 % faster.
  vec3 s1 = sqrt(lit), s2 = sqrt(s1), s3 = sqrt(s2);
  vec3 encoded = mix(12.92 * lit,
                     0.554518984 * s1 + 0.899959924 * s2 - 0.488704976 * s3 + 0.0344275779,
                     step(vec3(0.0031308), lit));
#ifdef ALPHA_MASK
  frag_color = vec4(encoded, 1.0);
#else
  frag_color = vec4(encoded, v_color.a);
#endif
}
)";

using Matrix4 = Eigen::Matrix4f;  // column-major, like Mat4
using Vector3 = Eigen::Vector3f;

Vector3 ToEigen(const Vec3& v) { return {v[0], v[1], v[2]}; }
Matrix4 ToEigen(const Mat4& m) { return Eigen::Map<const Matrix4>(m.data()); }
Mat4 FromEigen(const Matrix4& m) {
  Mat4 out{};
  Eigen::Map<Matrix4>(out.data()) = m;
  return out;
}

bool AllFinite(const Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

void CheckCamera(const Camera& camera) {
  if (!AllFinite(camera.eye) || !AllFinite(camera.target) || !AllFinite(camera.up)) {
    throw std::runtime_error("camera eye, target and up must be finite");
  }
  if (!(camera.fov_y_deg > 0.0f && camera.fov_y_deg < 180.0f)) {
    throw std::runtime_error("camera fov_y_deg must be in (0, 180), got " +
                             std::to_string(camera.fov_y_deg));
  }
  if (!(camera.near_plane > 0.0f && camera.far_plane > camera.near_plane &&
        std::isfinite(camera.far_plane))) {
    throw std::runtime_error("camera planes must satisfy 0 < near < far, got near " +
                             std::to_string(camera.near_plane) + ", far " +
                             std::to_string(camera.far_plane));
  }
}

// clip_from_world with the image's y axis flipped: OpenGL's window origin is the bottom-left
// corner and glReadPixels returns the bottom row first, so rendering upside down makes the
// read-back rows come out top row first, as Image wants them, without a copy. The flip turns
// the screen-space winding round, which Impl compensates with glFrontFace(GL_CW).
Matrix4 ClipFromWorldFlipped(const Camera& camera, int width, int height) {
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  Matrix4 flip = Matrix4::Identity();
  flip(1, 1) = -1.0f;
  return flip *
         ToEigen(Perspective(camera.fov_y_deg, aspect, camera.near_plane, camera.far_plane)) *
         ToEigen(LookAt(camera.eye, camera.target, camera.up));
}

std::string GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "GL error " + std::to_string(error);
  }
}

std::string FirstLine(std::string text) {
  const std::size_t end = text.find('\n');
  if (end != std::string::npos) text.resize(end);
  return text;
}

// Makes the context current for one call and releases it when the call ends, however it ends.
class CurrentContext {
 public:
  explicit CurrentContext(GlContext& context) : context_(context) { context_.MakeCurrent(); }
  ~CurrentContext() { context_.Release(); }
  CurrentContext(const CurrentContext&) = delete;
  CurrentContext& operator=(const CurrentContext&) = delete;

 private:
  GlContext& context_;
};

}  // namespace

void KeepFreedMemoryInTheHeap() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    return true;
  }();
  (void)done;
}

std::string RendererOptions::Check() const {
  if (width < 1 || width > kMaxImageSide || height < 1 || height > kMaxImageSide) {
    return "renderer image size must be 1.." + std::to_string(kMaxImageSide) +
           " pixels a side, got " + std::to_string(width) + "x" + std::to_string(height);
  }
  if (msaa != 0 && msaa != 1 && msaa != 2 && msaa != 4 && msaa != 8 && msaa != 16) {
    return "renderer msaa must be 0, 1, 2, 4, 8 or 16 samples, got " + std::to_string(msaa);
  }
  if (backend != "auto" && backend != "egl" && backend != "osmesa") {
    return "unknown renderer backend '" + backend + "' (expected auto, egl or osmesa)";
  }
  return "";
}

struct Renderer::Impl {
  // GPU buffers of one Mesh, and what is needed to tell whether its indices changed.
  struct MeshBuffers {
    GLuint vertex_array = 0;
    GLuint vertex_buffer = 0;
    GLuint index_buffer = 0;
    std::size_t vertex_capacity_bytes = 0;
    std::size_t index_capacity_bytes = 0;
    std::vector<std::uint32_t> indices;  // as last uploaded
    std::uint32_t max_index = 0;
    long uploaded_in_render = -1;  // render number of the last vertex upload
    // Found while uploading, for sorting and the translucent pass.
    Vector3 center_in_model = Vector3::Zero();  // bounding-box centre
    bool has_translucent_vertex = false;
    bool one_color = false;  // every vertex has the colour of the first
    std::array<float, 4> color = {1, 1, 1, 1};
  };

  // One item to draw this frame.
  struct Draw {
    const DrawItem* item = nullptr;
    const MeshBuffers* buffers = nullptr;
    float view_depth = 0;  // distance of the bounding-box centre along the view direction
    // A scissored item's triangles that can reach its rectangle, in scissored_indices.
    bool culled = false;
    std::size_t first_index = 0;
    std::size_t index_count = 0;
  };

  RendererOptions options;
  std::unique_ptr<GlContext> context;
  GlApi gl;
  std::string gl_renderer;
  std::string gl_version;

  struct Program {
    GLuint program = 0;
    GLint u_clip_from_world = -1;
    GLint u_world_from_model = -1;
    GLint u_normal_world_from_model = -1;
    GLint u_opacity = -1;
    GLint u_base_color = -1;
    GLint u_eye_world = -1;
    GLint u_to_light_world = -1;
    GLint u_ambient = -1;
    GLint u_diffuse = -1;
    GLint u_specular = -1;
    GLint u_shininess = -1;
    GLint u_alpha_cutoff = -1;
    GLint u_clip_plane = -1;
    GLint u_color = -1;
  };
  // [alpha masked (DrawItem::alpha_cutoff > 0)][one colour for every vertex]
  Program programs[2][2];
  const Program* program_in_use = nullptr;

  // GL objects are not deleted one by one: destroying the context frees them all (it shares
  // nothing), and it may be destroyed on a thread where it is not current.
  // Drawn into: multisampled when options.msaa > 1, else the resolve target itself.
  GLuint draw_framebuffer = 0;
  // Single-sample colour, read back by glReadPixels.
  GLuint resolve_framebuffer = 0;

  std::unordered_map<const Mesh*, MeshBuffers> meshes;
  long render_count = 0;
  // This frame's triangles of scissored items that can reach their rectangles (see CullToScissor),
  // every item's after the other's, and the element buffer they are uploaded to.
  std::vector<std::uint32_t> scissored_indices;
  std::vector<float> window_xy;  // scratch: a mesh's vertices in window pixels
  std::vector<std::uint8_t> in_front;
  GLuint scissored_index_buffer = 0;
  std::size_t scissored_index_capacity_bytes = 0;

  Impl(const RendererOptions& options_in, std::unique_ptr<GlContext> context_in)
      : options(options_in), context(std::move(context_in)) {
    gl.Load(*context);
    gl_renderer = String(GL_RENDERER);
    gl_version = String(GL_VERSION);
    GLint major = 0;
    GLint minor = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33) {
      throw std::runtime_error(context->backend() + ": OpenGL " + gl_version +
                               " is older than 3.3");
    }
    for (int masked = 0; masked < 2; ++masked)
      for (int uniform_color = 0; uniform_color < 2; ++uniform_color)
        programs[masked][uniform_color] = CreateProgram(masked == 1, uniform_color == 1);
    CreateFramebuffers();
    CheckGlError("setting up the renderer");
  }

  std::string String(GLenum name) const {
    const GLubyte* text = gl.GetString(name);
    return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
  }

  void CheckGlError(const std::string& during) const {
    const GLenum error = gl.GetError();
    if (error != GL_NO_ERROR) {
      throw std::runtime_error(context->backend() + ": " + GlErrorName(error) + " while " + during);
    }
  }

  GLuint CompileShader(GLenum type, const char* source) {
    const GLuint shader = gl.CreateShader(type);
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint compiled = GL_FALSE;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &compiled);
    if (compiled != GL_TRUE) {
      std::string log(4096, '\0');
      GLsizei length = 0;
      gl.GetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), &length, log.data());
      log.resize(static_cast<std::size_t>(length));
      gl.DeleteShader(shader);
      throw std::runtime_error(context->backend() +
                               ": shader compilation failed: " + FirstLine(log));
    }
    return shader;
  }

  Program CreateProgram(bool alpha_mask, bool uniform_color) {
    const std::string defines = std::string(kShaderVersion) +
                                (alpha_mask ? "#define ALPHA_MASK\n" : "") +
                                (uniform_color ? "#define UNIFORM_COLOR\n" : "");
    const GLuint vertex_shader = CompileShader(GL_VERTEX_SHADER, (defines + kVertexShader).c_str());
    const std::string fragment_source = defines + kFragmentShader;
    const GLuint fragment_shader = CompileShader(GL_FRAGMENT_SHADER, fragment_source.c_str());
    Program p;
    const GLuint program = gl.CreateProgram();
    p.program = program;
    gl.AttachShader(program, vertex_shader);
    gl.AttachShader(program, fragment_shader);
    gl.LinkProgram(program);
    gl.DeleteShader(vertex_shader);
    gl.DeleteShader(fragment_shader);
    GLint linked = GL_FALSE;
    gl.GetProgramiv(program, GL_LINK_STATUS, &linked);
    if (linked != GL_TRUE) {
      std::string log(4096, '\0');
      GLsizei length = 0;
      gl.GetProgramInfoLog(program, static_cast<GLsizei>(log.size()), &length, log.data());
      log.resize(static_cast<std::size_t>(length));
      throw std::runtime_error(context->backend() + ": shader linking failed: " + FirstLine(log));
    }
    p.u_clip_from_world = gl.GetUniformLocation(program, "u_clip_from_world");
    p.u_world_from_model = gl.GetUniformLocation(program, "u_world_from_model");
    p.u_normal_world_from_model = gl.GetUniformLocation(program, "u_normal_world_from_model");
    p.u_opacity = gl.GetUniformLocation(program, "u_opacity");
    p.u_base_color = gl.GetUniformLocation(program, "u_base_color");
    p.u_eye_world = gl.GetUniformLocation(program, "u_eye_world");
    p.u_to_light_world = gl.GetUniformLocation(program, "u_to_light_world");
    p.u_ambient = gl.GetUniformLocation(program, "u_ambient");
    p.u_diffuse = gl.GetUniformLocation(program, "u_diffuse");
    p.u_specular = gl.GetUniformLocation(program, "u_specular");
    p.u_shininess = gl.GetUniformLocation(program, "u_shininess");
    p.u_alpha_cutoff = gl.GetUniformLocation(program, "u_alpha_cutoff");
    p.u_clip_plane = gl.GetUniformLocation(program, "u_clip_plane");
    p.u_color = gl.GetUniformLocation(program, "u_color");
    return p;
  }

  GLuint NewRenderbuffer(int samples, GLenum format) {
    GLuint renderbuffer = 0;
    gl.GenRenderbuffers(1, &renderbuffer);
    gl.BindRenderbuffer(GL_RENDERBUFFER, renderbuffer);
    if (samples > 1) {
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, options.width,
                                        options.height);
    } else {
      gl.RenderbufferStorage(GL_RENDERBUFFER, format, options.width, options.height);
    }
    return renderbuffer;
  }

  GLuint NewFramebuffer(GLuint color, GLuint depth, const char* what) {
    GLuint framebuffer = 0;
    gl.GenFramebuffers(1, &framebuffer);
    gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    if (depth != 0) {
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    }
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error(context->backend() + ": the " + what +
                               " framebuffer is incomplete (status " + std::to_string(status) +
                               ")");
    }
    return framebuffer;
  }

  void CreateFramebuffers() {
    GLint max_size = 0;
    gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    if (options.width > max_size || options.height > max_size) {
      throw std::runtime_error(
          context->backend() + ": image size " + std::to_string(options.width) + "x" +
          std::to_string(options.height) + " exceeds the maximum of " + std::to_string(max_size));
    }
    const int samples = options.msaa > 1 ? options.msaa : 0;
    if (samples > 0) {
      GLint max_samples = 0;
      gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
      if (samples > max_samples) {
        throw std::runtime_error(context->backend() + ": msaa " + std::to_string(samples) +
                                 " is not supported by " + gl_renderer + " (at most " +
                                 std::to_string(max_samples) + ")");
      }
    }
    // Plain 8-bit colour buffers holding sRGB-encoded values, so blending and the multisample
    // resolve average encoded values, as most real-time renderers do. sRGB buffers would
    // average light (slightly brighter edges and translucent mixes), but on llvmpipe they made
    // a 4x MSAA frame of 15k triangles about 25 % slower (per-sample conversions).
    const GLuint resolve_color = NewRenderbuffer(0, GL_RGBA8);
    if (samples > 0) {
      resolve_framebuffer = NewFramebuffer(resolve_color, 0, "resolve");
      const GLuint color = NewRenderbuffer(samples, GL_RGBA8);
      const GLuint depth = NewRenderbuffer(samples, GL_DEPTH_COMPONENT24);
      draw_framebuffer = NewFramebuffer(color, depth, "multisampled");
    } else {
      const GLuint depth = NewRenderbuffer(0, GL_DEPTH_COMPONENT24);
      resolve_framebuffer = NewFramebuffer(resolve_color, depth, "colour");
      draw_framebuffer = resolve_framebuffer;
    }
  }

  void ReleaseMeshBuffers(MeshBuffers& buffers) {
    gl.DeleteVertexArrays(1, &buffers.vertex_array);
    gl.DeleteBuffers(1, &buffers.vertex_buffer);
    gl.DeleteBuffers(1, &buffers.index_buffer);
  }

  // Uploads the mesh's vertices (every render: the head deforms every frame) and its indices
  // (only when they differ from the last upload), and measures what sorting needs.
  const MeshBuffers& Upload(const Mesh& mesh) {
    auto [it, inserted] = meshes.try_emplace(&mesh);
    MeshBuffers& buffers = it->second;
    if (inserted) {
      gl.GenVertexArrays(1, &buffers.vertex_array);
      gl.GenBuffers(1, &buffers.vertex_buffer);
      gl.GenBuffers(1, &buffers.index_buffer);
      gl.BindVertexArray(buffers.vertex_array);
      gl.BindBuffer(GL_ARRAY_BUFFER, buffers.vertex_buffer);
      // The element array binding is part of the vertex array object's state.
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers.index_buffer);
      const auto stride = static_cast<GLsizei>(sizeof(Vertex));
      gl.EnableVertexAttribArray(0);
      gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(offsetof(Vertex, position)));
      gl.EnableVertexAttribArray(1);
      gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(offsetof(Vertex, normal)));
      gl.EnableVertexAttribArray(2);
      gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(offsetof(Vertex, color)));
    } else {
      gl.BindVertexArray(buffers.vertex_array);
    }
    if (buffers.uploaded_in_render == render_count) return buffers;  // drawn twice this frame
    buffers.uploaded_in_render = render_count;

    if (mesh.indices.size() % 3 != 0) {
      throw std::runtime_error("mesh index count " + std::to_string(mesh.indices.size()) +
                               " is not a multiple of 3");
    }
    // A full comparison, not just size and address: callers may edit indices in place, and
    // comparing 45k indices costs a few microseconds.
    if (buffers.indices != mesh.indices) {
      buffers.indices = mesh.indices;
      buffers.max_index =
          mesh.indices.empty() ? 0 : *std::max_element(mesh.indices.begin(), mesh.indices.end());
      const std::size_t bytes = mesh.indices.size() * sizeof(std::uint32_t);
      if (bytes > buffers.index_capacity_bytes) {
        buffers.index_capacity_bytes = bytes;
        gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), mesh.indices.data(),
                      GL_STATIC_DRAW);
      } else if (bytes > 0) {
        gl.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                         mesh.indices.data());
      }
    }
    if (!mesh.indices.empty() && buffers.max_index >= mesh.vertices.size()) {
      throw std::runtime_error("mesh index " + std::to_string(buffers.max_index) +
                               " is out of range for " + std::to_string(mesh.vertices.size()) +
                               " vertices");
    }

    // No orphaning: Render() waits for the rasteriser before it returns (glReadPixels), so by
    // the next upload no draw still reads this buffer and glBufferSubData is a plain copy.
    // Orphaning would make llvmpipe allocate and free the whole buffer every frame.
    const std::size_t bytes = mesh.vertices.size() * sizeof(Vertex);
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers.vertex_buffer);
    if (bytes > buffers.vertex_capacity_bytes) {
      buffers.vertex_capacity_bytes = bytes;
      gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), mesh.vertices.data(),
                    GL_STREAM_DRAW);
    } else if (bytes > 0) {
      gl.BufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes), mesh.vertices.data());
    }

    Vector3 low = Vector3::Constant(std::numeric_limits<float>::max());
    Vector3 high = Vector3::Constant(std::numeric_limits<float>::lowest());
    bool translucent = false;
    bool one_color = !mesh.vertices.empty();
    const float* first_color = one_color ? mesh.vertices.front().color : nullptr;
    for (const Vertex& vertex : mesh.vertices) {
      const Vector3 p(vertex.position[0], vertex.position[1], vertex.position[2]);
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
      translucent = translucent || vertex.color[3] < 1.0f;
      one_color = one_color && vertex.color[0] == first_color[0] &&
                  vertex.color[1] == first_color[1] && vertex.color[2] == first_color[2] &&
                  vertex.color[3] == first_color[3];
    }
    buffers.one_color = one_color;
    if (one_color) std::copy(first_color, first_color + 4, buffers.color.begin());
    buffers.center_in_model =
        mesh.vertices.empty() ? Vector3::Zero() : Vector3(0.5f * (low + high));
    buffers.has_translucent_vertex = translucent;
    return buffers;
  }

  // Scene-wide uniforms of both programs, set once per frame.
  void SetSceneUniforms(const Program& p, const Scene& scene, const Matrix4& clip_from_world,
                        const Vector3& to_light) {
    gl.UseProgram(p.program);
    gl.UniformMatrix4fv(p.u_clip_from_world, 1, GL_FALSE, clip_from_world.data());
    gl.Uniform3fv(p.u_eye_world, 1, scene.camera.eye.data());
    gl.Uniform3fv(p.u_to_light_world, 1, to_light.data());
    gl.Uniform1f(p.u_ambient, scene.light.ambient);
    gl.Uniform1f(p.u_diffuse, scene.light.diffuse);
  }

  void SetItemUniforms(const Draw& draw, const Light& light) {
    const DrawItem& item = *draw.item;
    const bool one_color = draw.buffers->one_color;
    const Program& p = programs[item.alpha_cutoff > 0.0f ? 1 : 0][one_color ? 1 : 0];
    if (program_in_use != &p) {
      gl.UseProgram(p.program);
      program_in_use = &p;
    }
    const Matrix4 world_from_model = ToEigen(item.model);
    const Eigen::Matrix3f linear = world_from_model.topLeftCorner<3, 3>();
    const float determinant = linear.determinant();
    if (!std::isfinite(determinant) || std::abs(determinant) < 1e-30f) {
      throw std::runtime_error("draw item model matrix is singular or not finite");
    }
    const Eigen::Matrix3f normal_from_model = linear.inverse().transpose();
    gl.UniformMatrix4fv(p.u_world_from_model, 1, GL_FALSE, world_from_model.data());
    gl.UniformMatrix3fv(p.u_normal_world_from_model, 1, GL_FALSE, normal_from_model.data());
    gl.Uniform1f(p.u_opacity, std::clamp(item.opacity, 0.0f, 1.0f));
    const std::array<float, 4>& c = item.material.base_color;
    gl.Uniform4f(p.u_base_color, c[0], c[1], c[2], c[3]);
    const float specular = item.material.specular >= 0.0f ? item.material.specular : light.specular;
    const float shininess =
        item.material.shininess > 0.0f ? item.material.shininess : light.shininess;
    gl.Uniform1f(p.u_specular, specular);
    gl.Uniform1f(p.u_shininess, std::max(shininess, 1e-3f));
    gl.Uniform1f(p.u_alpha_cutoff, item.alpha_cutoff);
    if (item.clip_plane) {
      const std::array<float, 4>& plane = *item.clip_plane;
      gl.Uniform4f(p.u_clip_plane, plane[0], plane[1], plane[2], plane[3]);
      gl.Enable(GL_CLIP_DISTANCE0);
    } else {
      // Kept everywhere too: llvmpipe applies the last plane written to items drawn after a
      // clipped one even with the distance disabled.
      gl.Uniform4f(p.u_clip_plane, 0.0f, 0.0f, 0.0f, 1.0f);
      gl.Disable(GL_CLIP_DISTANCE0);
    }
    if (one_color) {
      // As the other shader computes it per vertex: vertex colour times base colour, alpha times
      // the opacity.
      const std::array<float, 4>& v = draw.buffers->color;
      gl.Uniform4f(p.u_color, v[0] * c[0], v[1] * c[1], v[2] * c[2],
                   v[3] * c[3] * std::clamp(item.opacity, 0.0f, 1.0f));
    }
  }

  void DrawElements(const Draw& draw) {
    if (draw.item->cull_back_faces) {
      gl.Enable(GL_CULL_FACE);
    } else {
      gl.Disable(GL_CULL_FACE);
    }
    if (const std::optional<PixelRect>& r = draw.item->scissor) {
      // Window rows run the image's way: ClipFromWorldFlipped draws the image upside down.
      const int x0 = std::clamp(r->x, 0, options.width);
      const int y0 = std::clamp(r->y, 0, options.height);
      const int x1 = std::clamp(r->x + std::max(r->width, 0), x0, options.width);
      const int y1 = std::clamp(r->y + std::max(r->height, 0), y0, options.height);
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(x0, y0, x1 - x0, y1 - y0);
    } else {
      gl.Disable(GL_SCISSOR_TEST);
    }
    gl.BindVertexArray(draw.buffers->vertex_array);
    if (draw.culled) {
      if (draw.index_count == 0) return;
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, scissored_index_buffer);
      gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(draw.index_count), GL_UNSIGNED_INT,
                      reinterpret_cast<const void*>(draw.first_index * sizeof(std::uint32_t)));
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, draw.buffers->index_buffer);
    } else {
      gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(draw.item->mesh->indices.size()),
                      GL_UNSIGNED_INT, nullptr);
    }
  }

  // Keeps, of a scissored item's triangles, those whose image box (a pixel larger, for llvmpipe's
  // half-pixel scissor) meets the rectangle, or that have a vertex near or behind the eye: the
  // others would cost llvmpipe their vertex shading and set-up only to be dropped.
  void CullToScissor(Draw& draw, const Matrix4& clip_from_world) {
    const Mesh& mesh = *draw.item->mesh;
    const PixelRect& r = *draw.item->scissor;
    const Matrix4 clip_from_model = clip_from_world * ToEigen(draw.item->model);
    window_xy.resize(2 * mesh.vertices.size());
    in_front.resize(mesh.vertices.size());
    const float half_w = 0.5f * static_cast<float>(options.width);
    const float half_h = 0.5f * static_cast<float>(options.height);
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const float* p = mesh.vertices[v].position;
      const Eigen::Vector4f clip = clip_from_model * Eigen::Vector4f(p[0], p[1], p[2], 1.0f);
      in_front[v] = clip.w() > 1e-6f;
      const float inv_w = in_front[v] ? 1.0f / clip.w() : 0.0f;
      window_xy[2 * v] = (clip.x() * inv_w + 1.0f) * half_w;
      window_xy[2 * v + 1] = (clip.y() * inv_w + 1.0f) * half_h;
    }
    const float x0 = static_cast<float>(r.x) - 1.0f, y0 = static_cast<float>(r.y) - 1.0f;
    const float x1 = static_cast<float>(r.x + std::max(r.width, 0)) + 1.0f;
    const float y1 = static_cast<float>(r.y + std::max(r.height, 0)) + 1.0f;
    draw.culled = true;
    draw.first_index = scissored_indices.size();
    const std::vector<std::uint32_t>& idx = mesh.indices;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
      const std::uint32_t a = idx[t], b = idx[t + 1], c = idx[t + 2];
      bool keep = !in_front[a] || !in_front[b] || !in_front[c];
      if (!keep) {
        const float lo_x = std::min({window_xy[2 * a], window_xy[2 * b], window_xy[2 * c]});
        const float hi_x = std::max({window_xy[2 * a], window_xy[2 * b], window_xy[2 * c]});
        const float lo_y =
            std::min({window_xy[2 * a + 1], window_xy[2 * b + 1], window_xy[2 * c + 1]});
        const float hi_y =
            std::max({window_xy[2 * a + 1], window_xy[2 * b + 1], window_xy[2 * c + 1]});
        keep = hi_x >= x0 && lo_x <= x1 && hi_y >= y0 && lo_y <= y1;
      }
      if (keep) scissored_indices.insert(scissored_indices.end(), {a, b, c});
    }
    draw.index_count = scissored_indices.size() - draw.first_index;
  }

  Image Render(const Scene& scene) {
    CheckCamera(scene.camera);
    const Matrix4 clip_from_world =
        ClipFromWorldFlipped(scene.camera, options.width, options.height);
    const Matrix4 camera_from_world =
        ToEigen(LookAt(scene.camera.eye, scene.camera.target, scene.camera.up));
    Vector3 to_light = ToEigen(scene.light.direction);
    if (!(to_light.norm() > 0.0f) || !to_light.allFinite()) {
      throw std::runtime_error("light direction must be a finite non-zero vector");
    }
    to_light.normalize();

    const CurrentContext current(*context);
    ++render_count;

    std::vector<Draw> opaque;
    std::vector<Draw> translucent;
    std::vector<Draw> overlays;
    scissored_indices.clear();
    for (const DrawItem& item : scene.items) {
      if (item.mesh == nullptr) throw std::runtime_error("draw item has no mesh");
      const MeshBuffers& buffers = Upload(*item.mesh);
      if (item.mesh->indices.empty() || !(item.opacity > 0.0f)) continue;
      const Vector3 center_in_world =
          (ToEigen(item.model) * buffers.center_in_model.homogeneous()).head<3>();
      const float view_depth = -(camera_from_world * center_in_world.homogeneous()).z();
      Draw draw{&item, &buffers, view_depth};
      if (item.scissor) CullToScissor(draw, clip_from_world);
      if (item.blend == BlendMode::kOverlay) {
        overlays.push_back(draw);
      } else if (item.alpha_cutoff <= 0.0f &&
                 (item.opacity < 1.0f || item.material.base_color[3] < 1.0f ||
                  buffers.has_translucent_vertex)) {
        translucent.push_back(draw);
      } else {
        opaque.push_back(draw);
      }
    }
    std::stable_sort(translucent.begin(), translucent.end(),
                     [](const Draw& a, const Draw& b) { return a.view_depth > b.view_depth; });
    if (!scissored_indices.empty()) {
      if (scissored_index_buffer == 0) gl.GenBuffers(1, &scissored_index_buffer);
      // Filled through the array binding: an element binding belongs to a vertex array.
      gl.BindBuffer(GL_ARRAY_BUFFER, scissored_index_buffer);
      const std::size_t bytes = scissored_indices.size() * sizeof(std::uint32_t);
      if (bytes > scissored_index_capacity_bytes) {
        scissored_index_capacity_bytes = bytes;
        gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), scissored_indices.data(),
                      GL_STREAM_DRAW);
      } else {
        gl.BufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                         scissored_indices.data());
      }
    }

    gl.BindFramebuffer(GL_FRAMEBUFFER, draw_framebuffer);
    gl.Viewport(0, 0, options.width, options.height);
    gl.Disable(GL_SCISSOR_TEST);  // it would limit the clear
    gl.Enable(GL_DEPTH_TEST);
    gl.FrontFace(GL_CW);  // see ClipFromWorldFlipped
    gl.CullFace(GL_BACK);
    gl.Enable(GL_MULTISAMPLE);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.DepthMask(GL_TRUE);
    gl.ClearColor(SrgbFromLinear(scene.background[0]), SrgbFromLinear(scene.background[1]),
                  SrgbFromLinear(scene.background[2]), 1.0f);
    gl.ClearDepth(1.0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    for (const auto& by_color : programs)
      for (const Program& p : by_color) SetSceneUniforms(p, scene, clip_from_world, to_light);
    program_in_use = nullptr;  // the last one set up is current; SetItemUniforms picks

    gl.Disable(GL_BLEND);
    gl.DepthFunc(GL_LESS);
    for (const Draw& draw : opaque) {
      SetItemUniforms(draw, scene.light);
      DrawElements(draw);
    }

    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    for (const Draw& draw : translucent) {
      SetItemUniforms(draw, scene.light);
      // Depth only: the item's nearest surface.
      gl.Disable(GL_BLEND);
      gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      gl.DepthMask(GL_TRUE);
      gl.DepthFunc(GL_LESS);
      DrawElements(draw);
      // Colour at exactly that surface (same vertex shader, so the same depths), blended.
      gl.Enable(GL_BLEND);
      gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      gl.DepthMask(GL_FALSE);
      gl.DepthFunc(GL_LEQUAL);
      DrawElements(draw);
    }
    // Overlays: in item order, blended, depth-tested against everything above, writing none.
    gl.Enable(GL_BLEND);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.DepthMask(GL_FALSE);
    gl.DepthFunc(GL_LESS);
    for (const Draw& draw : overlays) {
      SetItemUniforms(draw, scene.light);
      DrawElements(draw);
    }
    gl.Disable(GL_BLEND);
    gl.Disable(GL_SCISSOR_TEST);  // and the resolve
    gl.Disable(GL_CLIP_DISTANCE0);
    gl.DepthMask(GL_TRUE);
    gl.BindVertexArray(0);

    if (draw_framebuffer != resolve_framebuffer) {
      gl.BindFramebuffer(GL_READ_FRAMEBUFFER, draw_framebuffer);
      gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_framebuffer);
      gl.BlitFramebuffer(0, 0, options.width, options.height, 0, 0, options.width, options.height,
                         GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_framebuffer);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    Image image(options.width, options.height, 3);
    gl.ReadPixels(0, 0, options.width, options.height, GL_BGR, GL_UNSIGNED_BYTE, image.data());
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    CheckGlError("rendering");

    EvictUnusedMeshes();
    return image;
  }

  void EvictUnusedMeshes() {
    for (auto it = meshes.begin(); it != meshes.end();) {
      if (render_count - it->second.uploaded_in_render > kEvictAfterRenders) {
        ReleaseMeshBuffers(it->second);
        it = meshes.erase(it);
      } else {
        ++it;
      }
    }
  }
};

std::unique_ptr<Renderer> Renderer::Create(const RendererOptions& options) {
  if (const std::string reason = options.Check(); !reason.empty()) {
    throw std::runtime_error(reason);
  }
  const auto make = [&options](std::unique_ptr<GlContext> (*create_context)()) {
    auto impl = std::make_unique<Impl>(options, create_context());
    impl->context->Release();  // see the thread-safety note in renderer.h
    return impl;
  };
  std::unique_ptr<Impl> impl;
  if (options.backend == "egl") {
    impl = make(CreateEglContext);
  } else if (options.backend == "osmesa") {
    impl = make(CreateOsMesaContext);
  } else {
    try {
      impl = make(CreateEglContext);
    } catch (const std::exception& egl_error) {
      try {
        impl = make(CreateOsMesaContext);
      } catch (const std::exception& osmesa_error) {
        throw std::runtime_error(std::string("cannot create a renderer with EGL or OSMesa: ") +
                                 egl_error.what() + "; " + osmesa_error.what());
      }
    }
  }
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Renderer::~Renderer() = default;

Image Renderer::Render(const Scene& scene) { return impl_->Render(scene); }
const std::string& Renderer::backend() const { return impl_->context->backend(); }
const std::string& Renderer::gl_renderer() const { return impl_->gl_renderer; }
const std::string& Renderer::gl_version() const { return impl_->gl_version; }
const RendererOptions& Renderer::options() const { return impl_->options; }

Mat4 LookAt(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vector3 eye_world = ToEigen(eye);
  const Vector3 view = ToEigen(target) - eye_world;
  if (!(view.norm() > 0.0f)) throw std::runtime_error("camera eye and target coincide");
  const Vector3 forward = view.normalized();
  const Vector3 side_unnormalised = forward.cross(ToEigen(up));
  if (!(side_unnormalised.norm() > 1e-6f * ToEigen(up).norm())) {
    throw std::runtime_error("camera up is zero or parallel to the view direction");
  }
  const Vector3 side = side_unnormalised.normalized();
  const Vector3 true_up = side.cross(forward);
  Matrix4 camera_from_world = Matrix4::Identity();
  camera_from_world.block<1, 3>(0, 0) = side.transpose();
  camera_from_world.block<1, 3>(1, 0) = true_up.transpose();
  camera_from_world.block<1, 3>(2, 0) = -forward.transpose();
  camera_from_world(0, 3) = -side.dot(eye_world);
  camera_from_world(1, 3) = -true_up.dot(eye_world);
  camera_from_world(2, 3) = forward.dot(eye_world);
  return FromEigen(camera_from_world);
}

Mat4 Perspective(float fov_y_deg, float aspect, float near_plane, float far_plane) {
  const float f = 1.0f / std::tan(0.5f * fov_y_deg * std::numbers::pi_v<float> / 180.0f);
  Matrix4 clip_from_camera = Matrix4::Zero();
  clip_from_camera(0, 0) = f / aspect;
  clip_from_camera(1, 1) = f;
  clip_from_camera(2, 2) = (far_plane + near_plane) / (near_plane - far_plane);
  clip_from_camera(2, 3) = 2.0f * far_plane * near_plane / (near_plane - far_plane);
  clip_from_camera(3, 2) = -1.0f;
  return FromEigen(clip_from_camera);
}

Point2 ProjectToImage(const Camera& camera, int width, int height, const Vec3& point_in_world) {
  CheckCamera(camera);
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const Matrix4 clip_from_world =
      ToEigen(Perspective(camera.fov_y_deg, aspect, camera.near_plane, camera.far_plane)) *
      ToEigen(LookAt(camera.eye, camera.target, camera.up));
  const Eigen::Vector4f clip = clip_from_world * ToEigen(point_in_world).homogeneous();
  const double x_ndc = clip.x() / clip.w();
  const double y_ndc = clip.y() / clip.w();
  // NDC -1..1 spans the image's outer pixel edges; pixel centres sit at half-integers in
  // OpenGL's window coordinates and at integers in ours.
  return {0.5 * (x_ndc + 1.0) * width - 0.5, 0.5 * (1.0 - y_ndc) * height - 0.5};
}

Material MaterialFromPbr(const std::array<float, 4>& base_color_linear, float roughness,
                         float metallic) {
  const float r = std::clamp(roughness, 0.05f, 1.0f);
  Material material;
  material.base_color = base_color_linear;
  material.shininess = std::min(2.0f / (r * r * r * r) - 2.0f, 256.0f);
  material.shininess = std::max(material.shininess, 2.0f);
  // Energy roughly conserved: a tight highlight is a strong one. Faces are dielectrics (F0 about
  // 0.04); metals reflect their own colour much more.
  const float dielectric = 0.04f + 0.3f * (1.0f - r) * (1.0f - r);
  material.specular = dielectric + std::clamp(metallic, 0.0f, 1.0f) * (0.6f - dielectric);
  return material;
}

float SrgbFromLinear(float linear) {
  if (!(linear < 1.0f)) return 1.0f;  // exactly, where float rounding would give 1 - 1 ulp
  const float c = std::max(linear, 0.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float LinearFromSrgb(float srgb) {
  if (!(srgb < 1.0f)) return 1.0f;
  const float c = std::max(srgb, 0.0f);
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace avp::render
