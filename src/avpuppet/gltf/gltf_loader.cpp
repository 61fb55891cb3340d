#include "avpuppet/gltf/gltf_loader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "avpuppet/core/message_text.h"
#include "avpuppet/gltf/image_decode.h"
#include "avpuppet/gltf/vrm.h"

namespace avp::gltf {
namespace {

namespace fs = std::filesystem;

// Larger counts are not a face avatar but a damaged or hostile file; the bound also keeps every
// byte-range product below 2^64.
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 28;

std::string OneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) {
    text.pop_back();
  }
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "; ";
    } else if (c != '\r') {
      out += c;
    }
  }
  return out;
}

// A JSON number as written: integers without decimals.
std::string Number(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  std::ostringstream out;
  out << v;
  return out.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

const char* TypeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
  }
  return "unknown type";
}

const char* ComponentName(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
  }
  return "unknown component type";
}

int ComponentSize(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
  }
  return 0;
}

int ComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
  }
  return 0;  // matrices: never an attribute the loader reads
}

std::uint32_t ReadUnsigned(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// One component as a float: as stored for FLOAT, normalised to 0..1 / -1..1 for the others.
float ReadComponent(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return static_cast<float>(p[0]) / 255.0f;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return static_cast<float>(ReadUnsigned(p, component_type)) / 65535.0f;
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return std::max(static_cast<float>(v) / 127.0f, -1.0f);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return std::max(static_cast<float>(v) / 32767.0f, -1.0f);
    }
  }
  return 0.0f;
}

std::vector<unsigned char> ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the file");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ": cannot read the file");
  return bytes;
}

std::uint32_t Le32(const unsigned char* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

// The loader's installed image callback: keeps the encoded bytes of data: URI and external
// images for DecodeImage; images in a bufferView are left alone here (their range is not yet
// checked) and read after the loader's own checks.
bool KeepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  if (image->bufferView != -1) return true;
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// Everything one load needs: the model, the file name for messages, the asset being built.
class Loader {
 public:
  Loader(fs::path path, const LoadOptions& options) : path_(std::move(path)), options_(options) {}

  AvatarAsset Load() {
    asset_.source = path_;
    Parse();
    CheckRequiredExtensions();
    CheckBufferViews();
    LoadMaterials();
    LoadTargetsOfMeshes();
    LoadScene();
    if (asset_.primitives.empty()) Fail("no triangle mesh in the scene");
    LoadFaceExtras();
    VrmResult vrm = ReadVrm(model_, [this](const std::string& m) { Fail(m); });
    ApplyVrm(std::move(vrm));
    if (options_.require_targets) CheckUsableTargets();
    return std::move(asset_);
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw std::runtime_error(path_.string() + ": " + OneLine(problem));
  }
  void Warn(const std::string& text) { asset_.warnings.push_back(OneLine(text)); }

  // --- file and tinygltf ---------------------------------------------------------------------

  void CheckGlbLayout(const std::vector<unsigned char>& bytes) const {
    const std::uint64_t size = bytes.size();
    if (size < 20) Fail("truncated GLB: " + std::to_string(size) + " bytes, shorter than a header");
    const std::uint32_t version = Le32(&bytes[4]);
    const std::uint32_t length = Le32(&bytes[8]);
    if (version != 2) Fail("GLB version " + std::to_string(version) + ", only 2 is supported");
    if (length > size) {
      Fail("truncated GLB: the header says " + std::to_string(length) + " bytes, the file has " +
           std::to_string(size));
    }
    if (size > 0xffffffffu) Fail("GLB larger than 4 GB");
    std::uint64_t at = 12;
    bool first = true;
    while (at < length) {
      if (at + 8 > length) Fail("truncated GLB: a chunk header runs past the end of the file");
      const std::uint64_t chunk_length = Le32(&bytes[at]);
      const std::uint32_t chunk_type = Le32(&bytes[at + 4]);
      if (at + 8 + chunk_length > length) {
        Fail("truncated GLB: a chunk of " + std::to_string(chunk_length) + " bytes at byte " +
             std::to_string(at) + " runs past the end (" + std::to_string(length) + " bytes)");
      }
      if (first && chunk_type != 0x4E4F534Au) Fail("GLB's first chunk is not JSON");
      first = false;
      at += 8 + chunk_length;
    }
    if (first) Fail("truncated GLB: no JSON chunk");
  }

  void Parse() {
    const std::vector<unsigned char> bytes = ReadWholeFile(path_);
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(&KeepEncodedImage, nullptr);
    std::string err, warn;
    const std::string base_dir = path_.parent_path().string();
    bool ok = false;
    try {
      if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
        CheckGlbLayout(bytes);
        ok = gltf.LoadBinaryFromMemory(&model_, &err, &warn, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), base_dir);
      } else {
        std::size_t i = 0;
        if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
        while (i < bytes.size() && std::isspace(bytes[i])) ++i;
        if (i == bytes.size() || bytes[i] != '{') {
          Fail("not a glTF file (neither a GLB header nor a JSON object)");
        }
        ok = gltf.LoadASCIIFromString(&model_, &err, &warn,
                                      reinterpret_cast<const char*>(bytes.data()),
                                      static_cast<unsigned int>(bytes.size()), base_dir);
      }
    } catch (const std::runtime_error&) {
      throw;
    } catch (const std::exception& e) {
      Fail(std::string("not a valid glTF file: ") + e.what());
    }
    if (!ok) Fail("not a valid glTF file: " + (err.empty() ? std::string("unknown error") : err));
    for (const std::string& line : Lines(warn)) Warn(line);
  }

  void CheckRequiredExtensions() const {
    static const char* const kHarmless[] = {"KHR_materials_unlit", "KHR_texture_transform",
                                            "KHR_materials_emissive_strength"};
    for (const std::string& ext : model_.extensionsRequired) {
      if (std::find(std::begin(kHarmless), std::end(kHarmless), ext) == std::end(kHarmless)) {
        Fail("requires the extension " + ext + ", which is not supported");
      }
    }
  }

  void CheckBufferViews() const {
    for (std::size_t i = 0; i < model_.bufferViews.size(); ++i) {
      const tinygltf::BufferView& view = model_.bufferViews[i];
      if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model_.buffers.size()) {
        Fail("bufferView " + std::to_string(i) + " refers to buffer " +
             std::to_string(view.buffer) + ", which does not exist");
      }
      const std::uint64_t have = model_.buffers[static_cast<std::size_t>(view.buffer)].data.size();
      const std::uint64_t end = std::uint64_t{view.byteOffset} + view.byteLength;
      if (view.byteOffset > have || view.byteLength > have || end > have) {
        Fail("bufferView " + std::to_string(i) + " (bytes " + std::to_string(view.byteOffset) +
             ".." + std::to_string(end) + ") runs past the end of buffer " +
             std::to_string(view.buffer) + " (" + std::to_string(have) +
             " bytes): missing or short buffer");
      }
    }
  }

  // --- accessors -----------------------------------------------------------------------------

  const tinygltf::Accessor& AccessorAt(int index, const std::string& what) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
      Fail(what + " refers to accessor " + std::to_string(index) + ", which does not exist");
    }
    return model_.accessors[static_cast<std::size_t>(index)];
  }

  // The bytes of bufferView `view_index` (already checked against its buffer).
  std::pair<const unsigned char*, std::uint64_t> ViewBytes(int view_index,
                                                           const std::string& what) const {
    if (view_index < 0 || static_cast<std::size_t>(view_index) >= model_.bufferViews.size()) {
      Fail(what + " refers to bufferView " + std::to_string(view_index) + ", which does not exist");
    }
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(view_index)];
    const auto& data = model_.buffers[static_cast<std::size_t>(view.buffer)].data;
    return {data.data() + view.byteOffset, view.byteLength};
  }

  // Reads accessor `index` as `components` floats per element (dense data, then any sparse
  // substitution), after checking its type against `types`/`component_types` and every byte
  // range. `what` names the accessor's use for messages ("mesh 0 primitive 1 POSITION").
  std::vector<float> ReadFloats(int index, const std::string& what, std::vector<int> types,
                                std::vector<int> component_types, int* type_out = nullptr) const {
    const tinygltf::Accessor& a = AccessorAt(index, what);
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    if (std::find(types.begin(), types.end(), a.type) == types.end() ||
        std::find(component_types.begin(), component_types.end(), a.componentType) ==
            component_types.end()) {
      std::string allowed;
      for (int t : types) allowed += std::string(allowed.empty() ? "" : "/") + TypeName(t);
      allowed += " of";
      for (int c : component_types) allowed += std::string(" ") + ComponentName(c);
      Fail(name + " is " + TypeName(a.type) + " of " + ComponentName(a.componentType) +
           ", expected " + allowed + ": wrong accessor type");
    }
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized) {
      Fail(name + " has integer components that are not normalized: wrong accessor type");
    }
    if (type_out != nullptr) *type_out = a.type;
    const int n = ComponentCount(a.type);
    const int component_size = ComponentSize(a.componentType);
    const std::uint64_t element_size = static_cast<std::uint64_t>(n) * component_size;
    if (a.count > kMaxCount) Fail(name + " has an implausible count " + std::to_string(a.count));
    std::vector<float> out(a.count * static_cast<std::size_t>(n), 0.0f);
    if (a.bufferView >= 0) {
      const auto [bytes, length] = ViewBytes(a.bufferView, name);
      const std::uint64_t stride = Stride(a, element_size, name);
      CheckRange(name, a.byteOffset, stride, a.count, element_size, length, "its bufferView");
      for (std::size_t i = 0; i < a.count; ++i) {
        const unsigned char* e = bytes + a.byteOffset + i * stride;
        for (int c = 0; c < n; ++c) {
          out[i * n + c] = ReadComponent(e + c * component_size, a.componentType);
        }
      }
    } else if (!a.sparse.isSparse) {
      Fail(name + " has neither a bufferView nor sparse data");
    }
    if (a.sparse.isSparse) {
      const std::vector<std::uint32_t> at = SparseIndices(a, name);
      const auto [values, length] = ViewBytes(a.sparse.values.bufferView, name + " sparse values");
      if (a.sparse.values.byteOffset < 0) Fail(name + " sparse values have a negative byteOffset");
      CheckRange(name + " sparse values", static_cast<std::uint64_t>(a.sparse.values.byteOffset),
                 element_size, at.size(), element_size, length, "their bufferView");
      for (std::size_t i = 0; i < at.size(); ++i) {
        const unsigned char* e = values + a.sparse.values.byteOffset + i * element_size;
        for (int c = 0; c < n; ++c) {
          out[at[i] * n + c] = ReadComponent(e + c * component_size, a.componentType);
        }
      }
    }
    for (float v : out) {
      if (!std::isfinite(v)) Fail(name + " holds a value that is not finite");
    }
    return out;
  }

  std::uint64_t Stride(const tinygltf::Accessor& a, std::uint64_t element_size,
                       const std::string& name) const {
    const auto& view = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    if (view.byteStride == 0) return element_size;
    if (view.byteStride < element_size) {
      Fail(name + ": bufferView " + std::to_string(a.bufferView) + " has byteStride " +
           std::to_string(view.byteStride) + ", less than an element (" +
           std::to_string(element_size) + " bytes)");
    }
    return view.byteStride;
  }

  // Elements `count` of `element_size` bytes every `stride` from `offset` must lie in `length`.
  void CheckRange(const std::string& name, std::uint64_t offset, std::uint64_t stride,
                  std::uint64_t count, std::uint64_t element_size, std::uint64_t length,
                  const char* container) const {
    if (count == 0) return;
    if (offset > length || stride > kMaxCount || (count - 1) * stride + element_size > length ||
        offset + (count - 1) * stride + element_size > length) {
      Fail(name + " runs past the end of " + container + " (needs " +
           std::to_string(offset + (count - 1) * stride + element_size) + " bytes, has " +
           std::to_string(length) + ")");
    }
  }

  std::vector<std::uint32_t> SparseIndices(const tinygltf::Accessor& a,
                                           const std::string& name) const {
    const auto& s = a.sparse;
    if (s.count < 1 || static_cast<std::uint64_t>(s.count) > a.count) {
      Fail(name + " has sparse count " + std::to_string(s.count) + " for " +
           std::to_string(a.count) + " elements");
    }
    const int type = s.indices.componentType;
    if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      Fail(name + " sparse indices are " + ComponentName(type) + ", not an unsigned integer type");
    }
    const auto [bytes, length] = ViewBytes(s.indices.bufferView, name + " sparse indices");
    if (s.indices.byteOffset < 0) Fail(name + " sparse indices have a negative byteOffset");
    const std::uint64_t size = static_cast<std::uint64_t>(ComponentSize(type));
    CheckRange(name + " sparse indices", static_cast<std::uint64_t>(s.indices.byteOffset), size,
               static_cast<std::uint64_t>(s.count), size, length, "their bufferView");
    std::vector<std::uint32_t> indices(static_cast<std::size_t>(s.count));
    for (std::size_t i = 0; i < indices.size(); ++i) {
      indices[i] = ReadUnsigned(bytes + s.indices.byteOffset + i * size, type);
      if (indices[i] >= a.count) {
        Fail(name + " sparse index " + std::to_string(indices[i]) + " is out of range of its " +
             std::to_string(a.count) + " elements");
      }
    }
    return indices;
  }

  std::vector<std::uint32_t> ReadIndices(int index, const std::string& what) const {
    const tinygltf::Accessor& a = AccessorAt(index, what);
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    const int type = a.componentType;
    if (a.type != TINYGLTF_TYPE_SCALAR || (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                           type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                           type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
      Fail(name + " is " + TypeName(a.type) + " of " + ComponentName(type) +
           ", expected SCALAR of UNSIGNED_BYTE/SHORT/INT: wrong accessor type");
    }
    if (a.sparse.isSparse) Fail(name + ": sparse index accessors are not supported");
    if (a.bufferView < 0) Fail(name + " has no bufferView");
    if (a.count > kMaxCount) Fail(name + " has an implausible count " + std::to_string(a.count));
    const auto [bytes, length] = ViewBytes(a.bufferView, name);
    const std::uint64_t size = static_cast<std::uint64_t>(ComponentSize(type));
    const std::uint64_t stride = Stride(a, size, name);
    CheckRange(name, a.byteOffset, stride, a.count, size, length, "its bufferView");
    std::vector<std::uint32_t> out(a.count);
    for (std::size_t i = 0; i < a.count; ++i) {
      out[i] = ReadUnsigned(bytes + a.byteOffset + i * stride, type);
    }
    return out;
  }

  // --- materials and textures ----------------------------------------------------------------

  void LoadMaterials() {
    std::map<int, int> texture_of_image;
    for (std::size_t i = 0; i < model_.materials.size(); ++i) {
      const tinygltf::Material& m = model_.materials[i];
      Material out;
      out.name = m.name;
      const auto& pbr = m.pbrMetallicRoughness;
      if (pbr.baseColorFactor.size() == 4) {
        out.base_color_factor = {
            static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
            static_cast<float>(pbr.baseColorFactor[2]), static_cast<float>(pbr.baseColorFactor[3])};
      }
      out.metallic_factor = static_cast<float>(pbr.metallicFactor);
      out.roughness_factor = static_cast<float>(pbr.roughnessFactor);
      if (m.alphaMode == "MASK") {
        out.alpha_mode = AlphaMode::kMask;
      } else if (m.alphaMode == "BLEND") {
        out.alpha_mode = AlphaMode::kBlend;
      } else if (m.alphaMode != "OPAQUE" && !m.alphaMode.empty()) {
        Warn("material " + std::to_string(i) + " has alphaMode '" + m.alphaMode +
             "', read as OPAQUE");
      }
      out.alpha_cutoff = static_cast<float>(m.alphaCutoff);
      out.double_sided = m.doubleSided;
      out.optional = m.extras.Has("optional") && m.extras.Get("optional").IsBool() &&
                     m.extras.Get("optional").Get<bool>();
      const int texture = pbr.baseColorTexture.index;
      if (texture >= 0) {
        const std::string what = "material " + std::to_string(i) + " base-colour texture";
        if (static_cast<std::size_t>(texture) >= model_.textures.size()) {
          Fail(what + " " + std::to_string(texture) + " does not exist");
        }
        const int image = model_.textures[static_cast<std::size_t>(texture)].source;
        if (pbr.baseColorTexture.texCoord != 0) {
          Warn(what + " uses TEXCOORD_" + std::to_string(pbr.baseColorTexture.texCoord) +
               "; only TEXCOORD_0 is loaded");
        }
        if (image < 0) {
          Warn(what + " has no image source this loader reads (an extension's?); ignored");
        } else if (static_cast<std::size_t>(image) >= model_.images.size()) {
          Fail(what + " refers to image " + std::to_string(image) + ", which does not exist");
        } else {
          auto [it, added] =
              texture_of_image.emplace(image, static_cast<int>(asset_.textures.size()));
          if (added) asset_.textures.push_back(DecodeTexture(image));
          out.base_color_texture = it->second;
        }
      }
      asset_.materials.push_back(std::move(out));
    }
  }

  TextureImage DecodeTexture(int index) const {
    const tinygltf::Image& image = model_.images[static_cast<std::size_t>(index)];
    const std::string what =
        "image " + std::to_string(index) +
        (image.uri.empty() || image.uri.rfind("data:", 0) == 0 ? std::string()
                                                               : " ('" + image.uri + "')");
    const unsigned char* bytes = nullptr;
    std::uint64_t length = 0;
    if (image.bufferView >= 0) {
      std::tie(bytes, length) = ViewBytes(image.bufferView, what);
    } else if (image.as_is) {
      bytes = image.image.data();
      length = image.image.size();
    }
    if (bytes == nullptr || length == 0) Fail(what + " could not be read (missing file?)");
    TextureImage out;
    std::string error;
    if (!DecodeImage(bytes, length, &out.width, &out.height, &out.rgba, &error)) {
      Fail(what + " could not be decoded: " + error);
    }
    out.name = !image.name.empty() ? image.name
               : !image.uri.empty() && image.uri.rfind("data:", 0) != 0
                   ? image.uri
                   : "image " + std::to_string(index);
    return out;
  }

  // --- meshes and morph targets --------------------------------------------------------------

  void LoadTargetsOfMeshes() {
    first_target_.assign(model_.meshes.size(), 0);
    for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
      const tinygltf::Mesh& mesh = model_.meshes[m];
      first_target_[m] = static_cast<int>(asset_.targets.size());
      const std::size_t count = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        if (mesh.primitives[p].targets.size() != count) {
          Fail("mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " has " +
               std::to_string(mesh.primitives[p].targets.size()) +
               " morph targets, its primitive 0 has " + std::to_string(count));
        }
      }
      std::vector<std::string> names = TargetNames(mesh.extras, count);
      if (names.empty() && !mesh.primitives.empty()) {
        names = TargetNames(mesh.primitives[0].extras, count);
      }
      if (!mesh.weights.empty() && mesh.weights.size() != count) {
        Warn("mesh " + std::to_string(m) + " has " + std::to_string(mesh.weights.size()) +
             " default weights for " + std::to_string(count) + " morph targets; ignored");
      }
      for (std::size_t t = 0; t < count; ++t) {
        MorphTarget target;
        target.name = names.empty() ? std::string() : names[t];  // empty: named after VRM
        target.mesh = static_cast<int>(m);
        target.index = static_cast<int>(t);
        if (mesh.weights.size() == count)
          target.default_weight = static_cast<float>(mesh.weights[t]);
        asset_.targets.push_back(std::move(target));
      }
    }
  }

  // extras.targetNames when it is an array of `count` strings, else empty.
  std::vector<std::string> TargetNames(const tinygltf::Value& extras, std::size_t count) {
    if (!extras.IsObject() || !extras.Has("targetNames")) return {};
    const tinygltf::Value& names = extras.Get("targetNames");
    std::vector<std::string> out;
    if (names.IsArray() && names.ArrayLen() == count) {
      for (std::size_t i = 0; i < count; ++i) {
        const tinygltf::Value& n = names.Get(static_cast<int>(i));
        if (!n.IsString()) return {};
        out.push_back(n.Get<std::string>());
      }
      return out;
    }
    Warn("extras.targetNames is not an array of " + std::to_string(count) + " names; ignored");
    return {};
  }

  void LoadScene() {
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      int scene = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (static_cast<std::size_t>(scene) >= model_.scenes.size()) {
        Fail("the default scene " + std::to_string(scene) + " does not exist");
      }
      roots = model_.scenes[static_cast<std::size_t>(scene)].nodes;
    } else {
      std::vector<bool> is_child(model_.nodes.size(), false);
      for (const tinygltf::Node& node : model_.nodes) {
        for (int c : node.children) {
          if (c >= 0 && static_cast<std::size_t>(c) < is_child.size()) {
            is_child[static_cast<std::size_t>(c)] = true;
          }
        }
      }
      for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
        if (!is_child[i]) roots.push_back(static_cast<int>(i));
      }
    }
    world_from_node_.assign(model_.nodes.size(), std::nullopt);
    primitive_of_.clear();
    for (int root : roots) Visit(root, Mat4{}, 0);
  }

  static Mat4 LocalTransform(const tinygltf::Node& node, bool* ok) {
    Mat4 local;
    *ok = true;
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16) {
        *ok = false;
        return local;
      }
      for (int i = 0; i < 16; ++i) local.m[i] = static_cast<float>(node.matrix[i]);
      return local;
    }
    if ((!node.translation.empty() && node.translation.size() != 3) ||
        (!node.rotation.empty() && node.rotation.size() != 4) ||
        (!node.scale.empty() && node.scale.size() != 3)) {
      *ok = false;
      return local;
    }
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
    for (std::size_t i = 0; i < node.translation.size(); ++i) t[i] = node.translation[i];
    for (std::size_t i = 0; i < node.rotation.size(); ++i) q[i] = node.rotation[i];
    for (std::size_t i = 0; i < node.scale.size(); ++i) s[i] = node.scale[i];
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (qn > 0) {
      for (double& c : q) c /= qn;
    }
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                         2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                         2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; ++c) {
      for (int row = 0; row < 3; ++row)
        local.m[c * 4 + row] = static_cast<float>(r[c * 3 + row] * s[c]);
    }
    for (int row = 0; row < 3; ++row) local.m[12 + row] = static_cast<float>(t[row]);
    return local;
  }

  void Visit(int index, const Mat4& world_from_parent, int depth) {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.nodes.size()) {
      Fail("node " + std::to_string(index) + " is referenced but does not exist");
    }
    if (depth > 256 || world_from_node_[static_cast<std::size_t>(index)].has_value()) {
      Fail("node " + std::to_string(index) +
           " is reached twice: the node hierarchy has a cycle or a shared child");
    }
    const tinygltf::Node& node = model_.nodes[static_cast<std::size_t>(index)];
    bool ok = true;
    const Mat4 world = world_from_parent * LocalTransform(node, &ok);
    if (!ok)
      Fail("node " + std::to_string(index) + " has a malformed matrix/translation/rotation/scale");
    world_from_node_[static_cast<std::size_t>(index)] = world;
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model_.meshes.size()) {
        Fail("node " + std::to_string(index) + " refers to mesh " + std::to_string(node.mesh) +
             ", which does not exist");
      }
      if (node.skin >= 0) {
        Warn("node " + std::to_string(index) + " is skinned; skinning is ignored (bind pose)");
      }
      LoadMesh(index, node.mesh, world);
    }
    for (int child : node.children) Visit(child, world, depth + 1);
  }

  void LoadMesh(int node, int mesh_index, const Mat4& world) {
    const tinygltf::Mesh& mesh = model_.meshes[static_cast<std::size_t>(mesh_index)];
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const std::string what =
          "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p);
      Primitive out;
      if (!LoadPrimitive(mesh.primitives[p], mesh_index, what, &out)) continue;
      out.node = node;
      out.mesh = mesh_index;
      out.mesh_primitive = static_cast<int>(p);
      out.world_from_mesh = world;
      const tinygltf::Value& extras = mesh.primitives[p].extras;
      if (extras.IsObject() && extras.Has("name") && extras.Get("name").IsString()) {
        out.name = extras.Get("name").Get<std::string>();
      } else {
        out.name = (mesh.name.empty() ? "mesh " + std::to_string(mesh_index) : mesh.name) + "/" +
                   std::to_string(p);
      }
      if (extras.IsObject() && extras.Has("optional") && extras.Get("optional").IsBool()) {
        out.optional = extras.Get("optional").Get<bool>();
      }
      if (out.material >= 0 && asset_.materials[static_cast<std::size_t>(out.material)].optional) {
        out.optional = true;
      }
      primitive_of_.emplace(std::make_pair(mesh_index, static_cast<int>(p)),
                            static_cast<int>(asset_.primitives.size()));
      asset_.primitives.push_back(std::move(out));
    }
  }

  // Reads one primitive; false (with a warning) for primitives that are not triangles.
  bool LoadPrimitive(const tinygltf::Primitive& prim, int mesh_index, const std::string& what,
                     Primitive* out) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      Warn(what + " has mode " + std::to_string(mode) + " (points or lines); skipped");
      return false;
    }
    const auto attribute = [&](const char* name) {
      const auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int position = attribute("POSITION");
    if (position < 0) Fail(what + " has no POSITION attribute");
    const std::vector<float> p = ReadFloats(position, what + " POSITION", {TINYGLTF_TYPE_VEC3},
                                            {TINYGLTF_COMPONENT_TYPE_FLOAT});
    const std::size_t n = p.size() / 3;
    if (n == 0) Fail(what + " has no vertices");
    out->positions.resize(n);
    for (std::size_t i = 0; i < n; ++i) out->positions[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};

    const auto check_count = [&](const std::vector<float>& values, int components,
                                 const std::string& name) {
      if (values.size() != n * static_cast<std::size_t>(components)) {
        Fail(what + " " + name + " has " + std::to_string(values.size() / components) +
             " elements for " + std::to_string(n) + " vertices");
      }
    };

    // Indices first: the computed normals need them.
    if (prim.indices >= 0) {
      out->indices = ReadIndices(prim.indices, what + " indices");
    } else {
      out->indices.resize(n);
      for (std::size_t i = 0; i < n; ++i) out->indices[i] = static_cast<std::uint32_t>(i);
    }
    for (std::uint32_t i : out->indices) {
      if (i >= n) {
        Fail(what + " index " + std::to_string(i) + " is out of range of its " + std::to_string(n) +
             " vertices");
      }
    }
    out->indices = Triangulate(std::move(out->indices), mode);
    if (mode == TINYGLTF_MODE_TRIANGLES && out->indices.size() % 3 != 0) {
      Fail(what + " has " + std::to_string(out->indices.size()) +
           " indices, not a multiple of 3 for triangles");
    }
    if (out->indices.empty()) {
      Warn(what + " has no triangles; skipped");
      return false;
    }

    if (const int normal = attribute("NORMAL"); normal >= 0) {
      const std::vector<float> v = ReadFloats(normal, what + " NORMAL", {TINYGLTF_TYPE_VEC3},
                                              {TINYGLTF_COMPONENT_TYPE_FLOAT});
      check_count(v, 3, "NORMAL");
      out->normals.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        out->normals[i] = Normalised({v[3 * i], v[3 * i + 1], v[3 * i + 2]}, {0, 0, 1});
      }
    } else {
      out->normals = SmoothNormals(out->positions, out->indices);
      out->normals_computed = true;
    }
    if (const int uv = attribute("TEXCOORD_0"); uv >= 0) {
      const std::vector<float> v =
          ReadFloats(uv, what + " TEXCOORD_0", {TINYGLTF_TYPE_VEC2},
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      check_count(v, 2, "TEXCOORD_0");
      out->texcoords.resize(n);
      for (std::size_t i = 0; i < n; ++i) out->texcoords[i] = {v[2 * i], v[2 * i + 1]};
    }
    if (const int color = attribute("COLOR_0"); color >= 0) {
      int type = 0;
      const std::vector<float> v =
          ReadFloats(color, what + " COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4},
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                     &type);
      const int c = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
      check_count(v, c, "COLOR_0");
      out->colors.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        out->colors[i] = {v[c * i], v[c * i + 1], v[c * i + 2], c == 4 ? v[c * i + 3] : 1.0f};
      }
    }
    if (prim.material >= 0) {
      if (static_cast<std::size_t>(prim.material) >= asset_.materials.size()) {
        Fail(what + " refers to material " + std::to_string(prim.material) +
             ", which does not exist");
      }
      out->material = prim.material;
    }

    for (std::size_t t = 0; t < prim.targets.size(); ++t) {
      const std::string target_what = what + " target " + std::to_string(t);
      const auto& attributes = prim.targets[t];
      std::vector<float> dp, dn;
      if (auto it = attributes.find("POSITION"); it != attributes.end()) {
        dp = ReadFloats(it->second, target_what + " POSITION", {TINYGLTF_TYPE_VEC3},
                        {TINYGLTF_COMPONENT_TYPE_FLOAT});
        check_count(dp, 3, "target " + std::to_string(t) + " POSITION");
      }
      if (auto it = attributes.find("NORMAL"); it != attributes.end()) {
        dn = ReadFloats(it->second, target_what + " NORMAL", {TINYGLTF_TYPE_VEC3},
                        {TINYGLTF_COMPONENT_TYPE_FLOAT});
        check_count(dn, 3, "target " + std::to_string(t) + " NORMAL");
      }
      TargetDeltas deltas;
      deltas.target = first_target_[static_cast<std::size_t>(mesh_index)] + static_cast<int>(t);
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 a = dp.empty() ? Vec3{} : Vec3{dp[3 * i], dp[3 * i + 1], dp[3 * i + 2]};
        const Vec3 b = dn.empty() ? Vec3{} : Vec3{dn[3 * i], dn[3 * i + 1], dn[3 * i + 2]};
        if (a.x != 0 || a.y != 0 || a.z != 0 || b.x != 0 || b.y != 0 || b.z != 0) {
          deltas.moved.push_back({static_cast<std::uint32_t>(i), a, b});
        }
      }
      if (!deltas.moved.empty()) out->morphs.push_back(std::move(deltas));
    }
    return true;
  }

  static std::vector<std::uint32_t> Triangulate(std::vector<std::uint32_t> in, int mode) {
    if (mode == TINYGLTF_MODE_TRIANGLES) return in;
    std::vector<std::uint32_t> out;
    for (std::size_t i = 2; i < in.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        out.insert(out.end(), {in[0], in[i - 1], in[i]});
      } else if (i % 2 == 0) {
        out.insert(out.end(), {in[i - 2], in[i - 1], in[i]});
      } else {
        out.insert(out.end(), {in[i - 1], in[i - 2], in[i]});
      }
    }
    return out;
  }

  static Vec3 Normalised(Vec3 v, Vec3 fallback) {
    const float length = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (!(length > 1e-20f)) return fallback;
    return {v.x / length, v.y / length, v.z / length};
  }

  // Area-weighted smooth normals (the cross product's length is twice the triangle's area).
  static std::vector<Vec3> SmoothNormals(const std::vector<Vec3>& p,
                                         const std::vector<std::uint32_t>& indices) {
    std::vector<Vec3> sum(p.size());
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
      const Vec3 a = p[indices[t]], b = p[indices[t + 1]], c = p[indices[t + 2]];
      const Vec3 u{b.x - a.x, b.y - a.y, b.z - a.z}, v{c.x - a.x, c.y - a.y, c.z - a.z};
      const Vec3 n{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
      for (int k = 0; k < 3; ++k) {
        Vec3& s = sum[indices[t + k]];
        s.x += n.x;
        s.y += n.y;
        s.z += n.z;
      }
    }
    for (Vec3& s : sum) s = Normalised(s, {0, 0, 1});
    return sum;
  }

  // --- extras, VRM, checks -------------------------------------------------------------------

  // The asset primitive of (mesh, mesh primitive) for extras that name them, or a failure.
  int AssetPrimitive(int mesh, double primitive, const std::string& what) const {
    const auto it = primitive_of_.find({mesh, static_cast<int>(primitive)});
    if (primitive != std::floor(primitive) || it == primitive_of_.end()) {
      Fail(what + " refers to primitive " + Number(primitive) + " of mesh " + std::to_string(mesh) +
           ", which is not a loaded triangle primitive");
    }
    return it->second;
  }

  static bool IsNumber(const tinygltf::Value& object, const char* key) {
    return object.IsObject() && object.Has(key) && object.Get(key).IsNumber();
  }

  void LoadFaceExtras() {
    for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
      const tinygltf::Value& extras = model_.meshes[m].extras;
      if (!extras.IsObject()) continue;
      const int mesh = static_cast<int>(m);
      if (extras.Has("landmarks68") && asset_.landmarks68.empty()) {
        const tinygltf::Value& list = extras.Get("landmarks68");
        if (!list.IsArray())
          Fail("mesh " + std::to_string(m) + " extras.landmarks68 is not an array");
        for (std::size_t i = 0; i < list.ArrayLen(); ++i) {
          const tinygltf::Value& l = list.Get(static_cast<int>(i));
          const std::string what =
              "mesh " + std::to_string(m) + " extras.landmarks68[" + std::to_string(i) + "]";
          if (!IsNumber(l, "id") || !IsNumber(l, "primitive") || !IsNumber(l, "vertex")) {
            Fail(what + " lacks a numeric id, primitive or vertex");
          }
          LandmarkVertex v;
          v.id = l.Get("id").GetNumberAsInt();
          v.primitive = AssetPrimitive(mesh, l.Get("primitive").GetNumberAsDouble(), what);
          const double vertex = l.Get("vertex").GetNumberAsDouble();
          const auto& positions =
              asset_.primitives[static_cast<std::size_t>(v.primitive)].positions;
          if (vertex < 0 || vertex != std::floor(vertex) ||
              vertex >= static_cast<double>(positions.size())) {
            Fail(what + " vertex " + Number(vertex) + " is out of range of its primitive's " +
                 std::to_string(positions.size()) + " vertices");
          }
          v.vertex = static_cast<std::uint32_t>(vertex);
          asset_.landmarks68.push_back(v);
        }
      }
      if (extras.Has("eyeballs") && extras.Get("eyeballs").IsObject()) {
        const tinygltf::Value& eyes = extras.Get("eyeballs");
        asset_.left_eye = ReadEyeball(eyes, "left", mesh);
        asset_.right_eye = ReadEyeball(eyes, "right", mesh);
      }
    }
  }

  std::optional<Eyeball> ReadEyeball(const tinygltf::Value& eyes, const char* side,
                                     int mesh) const {
    if (!eyes.Has(side)) return std::nullopt;
    const tinygltf::Value& e = eyes.Get(side);
    const std::string what = "mesh " + std::to_string(mesh) + " extras.eyeballs." + side;
    const auto vec3 = [&](const char* key) {
      if (!e.IsObject() || !e.Has(key) || !e.Get(key).IsArray() || e.Get(key).ArrayLen() != 3) {
        Fail(what + "." + key + " is not an array of 3 numbers");
      }
      float v[3];
      for (int i = 0; i < 3; ++i) {
        const tinygltf::Value& c = e.Get(key).Get(i);
        if (!c.IsNumber()) Fail(what + "." + key + " is not an array of 3 numbers");
        v[i] = static_cast<float>(c.GetNumberAsDouble());
      }
      return Vec3{v[0], v[1], v[2]};
    };
    Eyeball eye;
    eye.centre = vec3("centre");
    eye.forward = Normalised(vec3("forward"), {0, 0, 1});
    if (e.Has("primitives") && e.Get("primitives").IsArray()) {
      const tinygltf::Value& list = e.Get("primitives");
      for (std::size_t i = 0; i < list.ArrayLen(); ++i) {
        const tinygltf::Value& p = list.Get(static_cast<int>(i));
        if (!p.IsNumber()) Fail(what + ".primitives holds something other than a number");
        eye.primitives.push_back(AssetPrimitive(mesh, p.GetNumberAsDouble(), what));
      }
    }
    return eye;
  }

  void ApplyVrm(VrmResult vrm) {
    asset_.vrm_version = vrm.version;
    for (VrmExpression& e : vrm.expressions) {
      Expression out;
      out.name = std::move(e.name);
      out.preset = e.preset;
      out.is_binary = e.is_binary;
      for (const VrmBind& b : e.binds) {
        int mesh = b.mesh;
        const std::string what = "VRM expression '" + out.name + "'";
        if (b.node >= 0) {
          if (static_cast<std::size_t>(b.node) >= model_.nodes.size()) {
            Fail(what + " binds node " + std::to_string(b.node) + ", which does not exist");
          }
          mesh = model_.nodes[static_cast<std::size_t>(b.node)].mesh;
          if (mesh < 0)
            Fail(what + " binds node " + std::to_string(b.node) + ", which has no mesh");
        }
        if (mesh < 0 || static_cast<std::size_t>(mesh) >= model_.meshes.size()) {
          Fail(what + " binds mesh " + std::to_string(mesh) + ", which does not exist");
        }
        const int targets = (static_cast<std::size_t>(mesh) + 1 < first_target_.size()
                                 ? first_target_[static_cast<std::size_t>(mesh) + 1]
                                 : static_cast<int>(asset_.targets.size())) -
                            first_target_[static_cast<std::size_t>(mesh)];
        if (b.index < 0 || b.index >= targets) {
          Fail(what + " binds morph target " + std::to_string(b.index) + " of mesh " +
               std::to_string(mesh) + ", which has " + std::to_string(targets));
        }
        out.binds.push_back({first_target_[static_cast<std::size_t>(mesh)] + b.index, b.weight});
      }
      asset_.expressions.push_back(std::move(out));
    }
    for (std::size_t t = 0; t < asset_.targets.size(); ++t) {
      MorphTarget& target = asset_.targets[t];
      if (!target.name.empty()) continue;
      for (const Expression& e : asset_.expressions) {
        for (const Expression::Bind& b : e.binds) {
          if (target.name.empty() && b.target == static_cast<int>(t)) target.name = e.name;
        }
      }
      if (target.name.empty()) target.name = "target_" + std::to_string(target.index);
    }
    if (vrm.head_node >= 0) {
      if (static_cast<std::size_t>(vrm.head_node) >= model_.nodes.size()) {
        Fail("VRM head bone is node " + std::to_string(vrm.head_node) + ", which does not exist");
      }
      const auto& world = world_from_node_[static_cast<std::size_t>(vrm.head_node)];
      if (world.has_value()) {
        asset_.head = HeadBone{vrm.head_node, *world};
      } else {
        Warn("VRM head bone node " + std::to_string(vrm.head_node) + " is not in the scene");
      }
    }
  }

  void CheckUsableTargets() const {
    for (const Primitive& p : asset_.primitives) {
      for (const TargetDeltas& d : p.morphs) {
        for (const TargetDeltas::MovedVertex& m : d.moved) {
          const Vec3& v = m.position_delta;
          if (v.x != 0 || v.y != 0 || v.z != 0) return;
        }
      }
    }
    Fail("no usable morph targets (" + std::to_string(asset_.targets.size()) +
         " targets, none moves a vertex of the loaded primitives)");
  }

  fs::path path_;
  LoadOptions options_;
  tinygltf::Model model_;
  AvatarAsset asset_;
  std::vector<int> first_target_;                     // per glTF mesh: its first AvatarAsset target
  std::vector<std::optional<Mat4>> world_from_node_;  // per glTF node reached from the scene
  std::map<std::pair<int, int>, int> primitive_of_;   // (mesh, primitive) -> first instance
};

}  // namespace

AvatarAsset LoadAvatarAsset(const std::filesystem::path& path, const LoadOptions& options) {
  return WithFileErrors(path, [&] { return Loader(path, options).Load(); });
}

}  // namespace avp::gltf
