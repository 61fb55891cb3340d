// Offscreen rendering of lit triangle meshes to an avp::Image, with no display and no GPU.
//
// A Renderer owns one OpenGL 3.3 core-profile context, created through EGL on Mesa's
// surfaceless platform or, failing that, through OSMesa; on a machine without a GPU both run
// on llvmpipe, Mesa's multi-threaded software rasteriser. Each Render() draws a Scene into a
// multisampled framebuffer object (4x by default), resolves it and reads it back as a BGR image,
// top row first, in the project's pixel convention (core/types.h).
//
// It is built for the puppet's per-frame loop: a deforming head of 10-15k triangles whose
// vertices change every frame. Vertex data is re-uploaded on every Render() into buffers kept
// per Mesh (keyed by the Mesh's address); index data is uploaded again only when it changes.
//
// Cost on llvmpipe, 2 cores, 720x576, 4x MSAA (render_bench, a deforming 15k-triangle sphere
// 500 px across): about 12 ms a frame with back faces culled, 22 ms two-sided (a closed mesh
// drawn two-sided shades its hidden back half too), 21-33 ms as a translucent skin over an
// opaque object (translucent items are rasterised twice). Fragments and samples dominate:
// fewer pixels, DrawItem::cull_back_faces on closed meshes, or msaa = 0 (about half the time)
// are what make it faster.
//
// Inputs interpolated per pixel are llvmpipe's cost per triangle: a mesh whose vertices all have
// one colour is drawn by shaders that take that colour as a uniform (position and normal only).
//
// Shading: per-fragment Blinn-Phong with one directional light plus ambient, lit on both sides
// (back faces use the flipped normal), modulated by the interpolated vertex colours. Vertex and
// background colours are linear light; lighting is computed in linear light and the result is
// sRGB-encoded for the screen (SrgbFromLinear gives the output value of a flat colour). Alpha
// blending and the antialiasing resolve then mix encoded values, as most real-time renderers
// do (an sRGB framebuffer, which would mix light, costs llvmpipe about a quarter more time).
// Opaque items are drawn first; translucent ones (opacity < 1 or any vertex alpha < 1) after
// them, back to front by item, each blended over what is behind it with only its nearest
// surface visible (see Render()).
//
// Coordinates: right-handed world frame, y up; the camera looks from `eye` to `target`. A
// triangle's front face is counter-clockwise seen from the camera (this only matters for which
// side of a non-closed surface gets the flipped normal). Matrices are column-major 4x4 arrays,
// as OpenGL takes them.
//
// Thread safety: one thread at a time. Create() may run on any thread, and so may each later
// call: Render() makes the context current on the calling thread on entry and releases it on
// exit, so no GL context is left current between calls and a Renderer may be handed from one
// thread to another between calls (the pipeline creates and uses it on its render thread).
// Several Renderers may live in one process, on one or several threads. A Renderer releases
// whatever EGL/OSMesa context was current on the calling thread; do not interleave it with other
// OpenGL code on that thread without making that code's context current again.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::render {

// Column-major 4x4 matrix (element (row r, column c) at [4 * c + r]).
using Mat4 = std::array<float, 16>;
using Vec3 = std::array<float, 3>;

inline constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// One mesh vertex, laid out as the GPU buffers take it (no padding).
struct Vertex {
  float position[3] = {0, 0, 0};  // model frame, scene units
  float normal[3] = {0, 0, 1};    // model frame, any length; zero is lit as facing the camera
  float color[4] = {1, 1, 1, 1};  // RGBA, linear light 0..1; alpha < 1 makes the item translucent
};
static_assert(sizeof(Vertex) == 10 * sizeof(float), "Vertex must be tightly packed");

// An indexed triangle list: triangle t is vertices[indices[3t]], [3t + 1], [3t + 2].
struct Mesh {
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;
};

// A perspective camera.
struct Camera {
  Vec3 eye = {0, 0, 1};      // world frame, scene units
  Vec3 target = {0, 0, 0};   // the point at the image centre
  Vec3 up = {0, 1, 0};       // world direction that appears upwards; not parallel to the view
  float fov_y_deg = 20.0f;   // vertical field of view, degrees, in (0, 180)
  float near_plane = 0.1f;   // distances from the eye along the view direction, scene units,
  float far_plane = 100.0f;  // 0 < near < far; keep far / near below ~1e5 for depth precision
};

// One directional light plus ambient. The lit colour of a vertex colour c is
//   c * (ambient + diffuse * max(n.l, 0)) + specular * max(n.h, 0)^shininess
// (h the half-vector between the light and view directions), in linear light.
struct Light {
  Vec3 direction = {0.3f, 0.4f, 1.0f};  // world frame, from the scene towards the light; any length
  float ambient = 0.25f;
  float diffuse = 0.75f;
  float specular = 0.15f;
  float shininess = 24.0f;  // Blinn-Phong exponent, > 0
};

// What an item's surface is made of, on top of its vertex colours.
struct Material {
  // Linear RGBA multiplying every vertex colour (glTF's baseColorFactor). An alpha below 1 makes
  // the item translucent, as a vertex alpha does.
  std::array<float, 4> base_color = {1, 1, 1, 1};
  // Blinn-Phong highlight strength and exponent for this item; negative (or, for the exponent,
  // zero) means the scene Light's. MaterialFromPbr maps glTF roughness and metallic to both.
  float specular = -1.0f;
  float shininess = -1.0f;
};

// How a translucent item is blended.
enum class BlendMode {
  // Opaque if every alpha is 1, else a translucent item: sorted back to front by item and
  // drawn with only its nearest surface visible (see Renderer::Render).
  kAuto,
  // A thin decal or film over the opaque items (glTF alphaMode BLEND: eyelashes, tear films):
  // drawn after every other item, in item order, each triangle blended where it passes the
  // depth test, writing no depth.
  kOverlay,
};

// A rectangle of the output image in pixels: columns x .. x + width - 1, rows y .. y + height - 1,
// row 0 at the top (core/types.h).
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  friend bool operator==(const PixelRect&, const PixelRect&) = default;
};

// One mesh placed in the scene. The mesh must outlive the Render() call; its address is the
// key of the GPU buffers kept for it (see Renderer).
struct DrawItem {
  const Mesh* mesh = nullptr;
  Mat4 model = kIdentity;  // world_from_model; its upper 3x3 must be invertible
  float opacity = 1.0f;    // 0..1, multiplies every vertex alpha
  // Skip triangles seen from behind. Only for closed surfaces wound counter-clockwise seen from
  // outside and viewed from outside (an eyeball, a closed head): it halves their fragment work,
  // the larger part of a frame on llvmpipe. Open surfaces (lips, eyelids, a face mask) need it
  // off: their back faces are lit with the flipped normal.
  bool cull_back_faces = false;
  Material material;
  BlendMode blend = BlendMode::kAuto;
  // glTF alphaMode MASK: fragments whose alpha (vertex x base colour x opacity) is below it are
  // discarded, the others drawn opaque. 0 = no masking. Masked items are drawn with the opaque.
  float alpha_cutoff = 0.0f;
  // Draw only inside this rectangle (clipped to the image; empty = nothing). For parts that can
  // only be seen through an opening whose image box the caller knows (the inside of a mouth seen
  // between the lips): their triangles whose image box misses it are not submitted at all (the
  // renderer tests them on the CPU), and the rasteriser clips the others to it.
  // With multisampling llvmpipe (Mesa 22) places the rectangle's edges half a pixel up and left,
  // so samples of the pixel row above it and column left of it get through: keep a pixel margin.
  std::optional<PixelRect> scissor;
  // Keep only the part of the item where a*x + b*y + c*z + d >= 0 in its model frame (a cutaway:
  // the x-ray view's midsagittal section of the mouth). Draw such an item two-sided to see in.
  std::optional<std::array<float, 4>> clip_plane;
};

// A glTF metallic-roughness surface's highlight in this renderer's Blinn-Phong terms: rough
// surfaces get a weak, broad highlight, smooth ones a strong, tight one (the usual
// shininess = 2 / roughness^4 - 2 mapping, capped), metals a brighter one.
Material MaterialFromPbr(const std::array<float, 4>& base_color_linear, float roughness,
                         float metallic);

struct Scene {
  std::vector<DrawItem> items;
  Camera camera;
  Light light;
  Vec3 background = {0, 0, 0};  // linear RGB 0..1
};

struct RendererOptions {
  int width = 720;  // output image size, pixels
  int height = 576;
  // Samples per pixel of the multisampled framebuffer: 0 or 1 (no antialiasing), 2, 4, 8 or
  // 16 where the implementation has them (llvmpipe: at most 4). On llvmpipe 4x costs about
  // twice the time of no antialiasing (render_bench).
  int msaa = 4;
  // "auto" (EGL, then OSMesa if EGL fails), "egl" or "osmesa".
  std::string backend = "auto";

  // Empty if the options are usable, else why not.
  std::string Check() const;
};

class Renderer {
 public:
  // Creates the context, shaders and framebuffers. Throws std::runtime_error with a one-line
  // message naming what failed (bad options, no EGL/OSMesa, no 3.3 core context, MSAA level).
  static std::unique_ptr<Renderer> Create(const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the scene and returns it as a width x height BGR image, top row first. Throws
  // std::runtime_error for an invalid scene (null mesh, index out of range, index count not a
  // multiple of 3, degenerate camera) or a GL error.
  //
  // Opaque items are drawn in order with depth test and depth writes. Translucent items follow,
  // sorted back to front by the view depth of their bounding-box centres; each is drawn twice:
  // a depth-only pass, then a colour pass with depth writes off and alpha blending (source
  // over) that only keeps fragments at that depth. Without the depth pass a translucent skin
  // would show its own back faces and inner folds (the inside of the cheeks, the back of the
  // head) through itself; with it, only its nearest surface is blended over the opaque items
  // behind it, e.g. the tongue. Triangles of one translucent item are not sorted. Items with
  // BlendMode::kOverlay come last, in item order, in one blended pass without depth writes.
  // Items with an alpha_cutoff are drawn with the opaque ones by a second shader that discards.
  Image Render(const Scene& scene);

  // "egl" or "osmesa": the backend that `auto` (or the caller) chose.
  const std::string& backend() const;
  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& gl_renderer() const;
  // GL_VERSION, e.g. "4.5 (Core Profile) Mesa 22.3.6".
  const std::string& gl_version() const;
  const RendererOptions& options() const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The camera's view matrix (camera_from_world): camera at the origin looking down -z, y up.
// Throws std::runtime_error if eye == target or up is parallel to the view direction.
Mat4 LookAt(const Vec3& eye, const Vec3& target, const Vec3& up);
// OpenGL's perspective projection (clip_from_camera), depth mapped to [-1, 1].
Mat4 Perspective(float fov_y_deg, float aspect, float near_plane, float far_plane);
// Where a world point lands in an image of the given size rendered with `camera`: 0-based pixel
// coordinates, (0, 0) the centre of the top-left pixel, x right, y down (core/types.h).
// Throws std::runtime_error for a camera that Render() would reject.
Point2 ProjectToImage(const Camera& camera, int width, int height, const Vec3& point_in_world);

// The sRGB transfer function (IEC 61966-2-1) and its inverse, on 0..1.
float SrgbFromLinear(float linear);
float LinearFromSrgb(float srgb);

// llvmpipe allocates and frees several megabytes on every frame (shaded vertices, the binned
// scene). With glibc's default, adaptive thresholds that memory goes back to the kernel when it
// is freed and is faulted in again, page by page, on the next frame; on the 2-core virtual
// machines this project runs on, that cost about half the frame time (a 15k-triangle frame:
// 31 ms -> 15 ms without antialiasing). This fixes the thresholds so it stays in the heap for
// reuse: allocations below 32 MiB come from the heap, and up to 64 MiB of free memory at its
// top is retained. The setting is process-wide (glibc's mallopt), so the library never makes
// it: a program that renders calls it once at start-up (avpuppet's main, render_bench).
void KeepFreedMemoryInTheHeap();

}  // namespace avp::render
