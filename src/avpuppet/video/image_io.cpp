#include "avpuppet/video/image_io.h"

// libpng and libjpeg report errors by longjmp; each decoder and encoder below keeps its
// setjmp in a function whose own locals are plain C types, so no C++ destructor is skipped.
#include <jpeglib.h>
#include <png.h>
#include <csetjmp>
#include <cstdio>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/video/libav_decoder.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::video {
namespace fs = std::filesystem;

namespace {

std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool StartsWith(std::string_view bytes, std::string_view prefix) {
  return bytes.substr(0, prefix.size()) == prefix;
}

bool IsPng(std::string_view bytes) { return StartsWith(bytes, "\x89PNG\r\n\x1a\n"); }
bool IsJpeg(std::string_view bytes) { return StartsWith(bytes, "\xff\xd8\xff"); }

// The FFmpeg demuxer for the other formats LoadImage reads, by their signature.
const char* LibavImageFormat(std::string_view bytes) {
  if (StartsWith(bytes, "BM")) return "bmp_pipe";
  if (StartsWith(bytes, "II*") || StartsWith(bytes, "MM\0*")) return "tiff_pipe";
  if (StartsWith(bytes, "RIFF") && bytes.substr(8, 4) == "WEBP") return "webp_pipe";
  if (bytes.size() >= 2 && bytes[0] == 'P') {
    switch (bytes[1]) {
      case '1':
      case '4':
        return "pbm_pipe";
      case '2':
      case '5':
        return "pgm_pipe";
      case '3':
      case '6':
        return "ppm_pipe";
      default:
        break;
    }
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// PNG, with the transformations cv::imread(IMREAD_COLOR) asks libpng for (grfmt_png.cpp).

struct PngInput {
  const unsigned char* data;
  std::size_t size;
  std::size_t offset;
};

void PngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* input = static_cast<PngInput*>(png_get_io_ptr(png));
  if (input->size - input->offset < n) png_error(png, "truncated");
  std::memcpy(out, input->data + input->offset, n);
  input->offset += n;
}
[[noreturn]] void PngFail(png_structp png, png_const_charp) { std::longjmp(png_jmpbuf(png), 1); }
void PngIgnoreWarning(png_structp, png_const_charp) {}

// Decodes into *image (BGR); `rows` is the caller's scratch space. False on any error.
bool DecodePng(PngInput* input, Image* image, std::vector<png_bytep>* rows) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, PngFail, PngIgnoreWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, input, PngRead);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int color_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  if (bit_depth == 16) png_set_strip_16(png);  // IMREAD_COLOR is 8-bit: the high byte
  png_set_strip_alpha(png);                    // three channels: alpha dropped, not blended
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  if (color_type & PNG_COLOR_MASK_COLOR) {
    png_set_bgr(png);
  } else {
    png_set_gray_to_rgb(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (width == 0 || height == 0 || width > 1u << 16 || height > 1u << 16 ||
      png_get_rowbytes(png, info) != std::size_t{width} * 3) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  *image = Image(static_cast<int>(width), static_cast<int>(height), 3);
  rows->resize(height);
  for (png_uint_32 y = 0; y < height; ++y) (*rows)[y] = image->row(static_cast<int>(y));
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

void PngWrite(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}
void PngFlush(png_structp) {}

bool EncodePngInto(const Image& image, std::string* out, std::vector<png_bytep>* rows) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, PngFail, PngIgnoreWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, PngWrite, PngFlush);
  // OpenCV's default: tuned for speed (one filter, the fastest zlib level, run-length matches).
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, 3 /* Z_RLE */);
  const bool grey = image.channels() == 1;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width()),
               static_cast<png_uint_32>(image.height()), 8,
               grey ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  if (!grey) png_set_bgr(png);
  for (int y = 0; y < image.height(); ++y) {
    (*rows)[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.row(y));
  }
  png_write_image(png, rows->data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

// ---------------------------------------------------------------------------------------------
// JPEG, decoded as cv::imread(IMREAD_COLOR) does with libjpeg-turbo (grfmt_jpeg.cpp): default
// settings, straight to BGR (JCS_EXT_BGR, grey expanded by libjpeg), CMYK by OpenCV's formula.

struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
};

[[noreturn]] void JpegFail(j_common_ptr info) {
  std::longjmp(reinterpret_cast<JpegError*>(info->err)->jump, 1);
}
void JpegIgnoreMessage(j_common_ptr) {}

// *exif: the first APP1 marker's bytes after its 6-byte "Exif\0\0" header, as OpenCV takes
// them; *line: scratch space for CMYK scan lines.
bool DecodeJpeg(const unsigned char* data, std::size_t size, Image* image,
                std::vector<unsigned char>* exif, std::vector<unsigned char>* line) {
  jpeg_decompress_struct info;
  JpegError error;
  info.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = JpegFail;
  error.manager.output_message = JpegIgnoreMessage;
  if (setjmp(error.jump)) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
  jpeg_save_markers(&info, JPEG_APP0 + 1, 0xffff);
  jpeg_read_header(&info, TRUE);
  for (jpeg_saved_marker_ptr marker = info.marker_list; marker; marker = marker->next) {
    if (marker->marker != JPEG_APP0 + 1) continue;
    if (marker->data_length > 6) exif->assign(marker->data + 6, marker->data + marker->data_length);
    break;
  }
  const bool cmyk = info.num_components == 4;
  info.out_color_space = cmyk ? JCS_CMYK : JCS_EXT_BGR;
  info.out_color_components = cmyk ? 4 : 3;
  jpeg_start_decompress(&info);
  if (info.output_width == 0 || info.output_height == 0) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  *image = Image(static_cast<int>(info.output_width), static_cast<int>(info.output_height), 3);
  if (cmyk) line->resize(std::size_t{info.output_width} * 4);
  while (info.output_scanline < info.output_height) {
    const int y = static_cast<int>(info.output_scanline);
    JSAMPROW row = cmyk ? line->data() : image->row(y);
    jpeg_read_scanlines(&info, &row, 1);
    if (cmyk) {
      const unsigned char* p = line->data();
      std::uint8_t* bgr = image->row(y);
      for (JDIMENSION x = 0; x < info.output_width; ++x, p += 4, bgr += 3) {
        const int k = p[3];
        bgr[2] = static_cast<std::uint8_t>(k - ((255 - p[0]) * k >> 8));
        bgr[1] = static_cast<std::uint8_t>(k - ((255 - p[1]) * k >> 8));
        bgr[0] = static_cast<std::uint8_t>(k - ((255 - p[2]) * k >> 8));
      }
    }
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return true;
}

bool EncodeJpeg(const Image& image, int quality, unsigned char** out, unsigned long* out_size) {
  jpeg_compress_struct info;
  JpegError error;
  info.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = JpegFail;
  error.manager.output_message = JpegIgnoreMessage;
  if (setjmp(error.jump)) {
    jpeg_destroy_compress(&info);
    return false;
  }
  jpeg_create_compress(&info);
  jpeg_mem_dest(&info, out, out_size);
  info.image_width = static_cast<JDIMENSION>(image.width());
  info.image_height = static_cast<JDIMENSION>(image.height());
  const bool grey = image.channels() == 1;
  info.input_components = grey ? 1 : 3;
  info.in_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, quality, TRUE);
  jpeg_start_compress(&info, TRUE);
  while (info.next_scanline < info.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image.row(static_cast<int>(info.next_scanline)));
    jpeg_write_scanlines(&info, &row, 1);
  }
  jpeg_finish_compress(&info);
  jpeg_destroy_compress(&info);
  return true;
}

// The EXIF orientation tag (0x0112) of IFD0, 1 (upright) when absent or unreadable.
int ExifOrientation(const std::vector<unsigned char>& exif) {
  const unsigned char* d = exif.data();
  const std::size_t n = exif.size();
  if (n < 8) return 1;
  const bool little = d[0] == 'I' && d[1] == 'I';
  if (!little && !(d[0] == 'M' && d[1] == 'M')) return 1;
  auto u16 = [&](std::size_t at) -> unsigned {
    return little ? d[at] | d[at + 1] << 8 : d[at] << 8 | d[at + 1];
  };
  auto u32 = [&](std::size_t at) -> std::size_t {
    return little ? std::size_t{u16(at)} | std::size_t{u16(at + 2)} << 16
                  : std::size_t{u16(at)} << 16 | u16(at + 2);
  };
  if (u16(2) != 42) return 1;
  const std::size_t ifd = u32(4);
  if (ifd + 2 > n) return 1;
  const unsigned entries = u16(ifd);
  for (unsigned i = 0; i < entries; ++i) {
    const std::size_t entry = ifd + 2 + 12 * std::size_t{i};
    if (entry + 12 > n) break;
    if (u16(entry) == 0x0112) {
      const unsigned value = u16(entry + 8);
      return value >= 1 && value <= 8 ? static_cast<int>(value) : 1;
    }
  }
  return 1;
}

// OpenCV's ApplyExifOrientation (loadsave.cpp), with the same flips and transposes.
Image ApplyExifOrientation(Image image, int orientation) {
  if (orientation <= 1) return image;
  cv::Mat mat = AsMat(image);
  cv::Mat out;
  switch (orientation) {
    case 2:  // top-right: mirrored
      cv::flip(mat, out, 1);
      break;
    case 3:  // bottom-right: upside down
      cv::flip(mat, out, -1);
      break;
    case 4:  // bottom-left
      cv::flip(mat, out, 0);
      break;
    case 5:  // left-top
      cv::transpose(mat, out);
      break;
    case 6:  // right-top: a phone held upright
      cv::transpose(mat, out);
      cv::flip(out, out, 1);
      break;
    case 7:  // right-bottom
      cv::transpose(mat, out);
      cv::flip(out, out, -1);
      break;
    default:  // 8, left-bottom
      cv::transpose(mat, out);
      cv::flip(out, out, 0);
      break;
  }
  return ToImage(out);
}

std::optional<Image> DecodePngOrJpeg(std::string_view bytes) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  Image image;
  if (IsPng(bytes)) {
    PngInput input{data, bytes.size(), 0};
    std::vector<png_bytep> rows;
    if (!DecodePng(&input, &image, &rows)) return std::nullopt;
    return image;
  }
  if (IsJpeg(bytes)) {
    std::vector<unsigned char> exif, line;
    if (!DecodeJpeg(data, bytes.size(), &image, &exif, &line)) return std::nullopt;
    return ApplyExifOrientation(std::move(image), ExifOrientation(exif));
  }
  return std::nullopt;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read image: " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// PPM/PGM, BMP, TIFF and WebP through FFmpeg's image decoders (BGR through swscale).
std::optional<Image> DecodeWithLibav(const fs::path& path, const char* format) {
  LibavDecoder::OpenError error = LibavDecoder::OpenError::kNone;
  auto decoder = LibavDecoder::Open("file:" + path.string(), format, &error);
  if (!decoder) return std::nullopt;
  Image image;
  std::optional<double> position_s;
  if (!decoder->Read(&image, &position_s)) return std::nullopt;
  return image;
}

}  // namespace

bool IsImageFile(const fs::path& path) {
  static constexpr std::array<const char*, 9> kExtensions = {
      ".jpg", ".jpeg", ".png", ".ppm", ".pgm", ".bmp", ".tif", ".tiff", ".webp"};
  const std::string ext = LowerExtension(path);
  return std::any_of(kExtensions.begin(), kExtensions.end(),
                     [&](const char* e) { return ext == e; });
}

Image DecodeImage(std::string_view bytes, const std::string& what) {
  std::optional<Image> image = DecodePngOrJpeg(bytes);
  if (!image || image->empty()) throw std::runtime_error("cannot decode image: " + what);
  return std::move(*image);
}

Image LoadImage(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error((fs::exists(path, ec) ? "not a file: " : "no such file: ") +
                             path.string());
  }
  const std::string bytes = ReadBytes(path);
  std::optional<Image> image;
  if (IsPng(bytes) || IsJpeg(bytes)) {
    image = DecodePngOrJpeg(bytes);
  } else if (const char* format = LibavImageFormat(bytes)) {
    image = DecodeWithLibav(path, format);
  }
  if (!image || image->empty()) throw std::runtime_error("cannot decode image: " + path.string());
  return std::move(*image);
}

std::string EncodePng(const Image& image) {
  if (image.empty() || (image.channels() != 1 && image.channels() != 3)) {
    throw std::runtime_error("cannot encode a PNG from an empty or " +
                             std::to_string(image.channels()) + "-channel image");
  }
  std::string out;
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height()));
  if (!EncodePngInto(image, &out, &rows)) throw std::runtime_error("cannot encode PNG");
  return out;
}

void SaveImage(const fs::path& path, const Image& image) {
  if (image.empty()) throw std::runtime_error("cannot save an empty image: " + path.string());
  const std::string ext = LowerExtension(path);
  const bool jpeg = ext == ".jpg" || ext == ".jpeg";
  if (!jpeg && ext != ".png") {
    throw std::runtime_error("unsupported image extension (PNG or JPEG): " + path.string());
  }
  // Encoding in memory first means a failed encode never touches the file system.
  std::string bytes;
  bool encoded = image.channels() == 1 || image.channels() == 3;
  if (encoded && jpeg) {
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    encoded = EncodeJpeg(image, 95, &buffer, &size);
    const std::unique_ptr<unsigned char, decltype(&std::free)> owner(buffer, &std::free);
    if (encoded) bytes.assign(reinterpret_cast<const char*>(buffer), size);
  } else if (encoded) {
    std::vector<png_bytep> rows(static_cast<std::size_t>(image.height()));
    encoded = EncodePngInto(image, &bytes, &rows);
  }
  if (!encoded) throw std::runtime_error("cannot encode image: " + path.string());
  WriteFileAtomically(path, bytes);
}

}  // namespace avp::video
