#include "avpuppet/video/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "avpuppet/core/atomic_file.h"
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

}  // namespace

bool IsImageFile(const fs::path& path) {
  static constexpr std::array<const char*, 9> kExtensions = {
      ".jpg", ".jpeg", ".png", ".ppm", ".pgm", ".bmp", ".tif", ".tiff", ".webp"};
  const std::string ext = LowerExtension(path);
  return std::any_of(kExtensions.begin(), kExtensions.end(),
                     [&](const char* e) { return ext == e; });
}

Image LoadImage(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error((fs::exists(path, ec) ? "not a file: " : "no such file: ") +
                             path.string());
  }
  cv::Mat mat;
  try {
    mat = cv::imread(path.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    mat.release();  // reported below like any other undecodable file
  }
  if (mat.empty()) throw std::runtime_error("cannot decode image: " + path.string());
  return ToImage(mat);
}

void SaveImage(const fs::path& path, const Image& image) {
  if (image.empty()) throw std::runtime_error("cannot save an empty image: " + path.string());
  if (!IsImageFile(path)) {
    throw std::runtime_error("unsupported image extension: " + path.string());
  }
  // Encoding in memory first means a failed encode never touches the file system.
  std::vector<uchar> bytes;
  bool encoded = false;
  try {
    std::vector<int> params;
    const std::string ext = LowerExtension(path);
    if (ext == ".jpg" || ext == ".jpeg") params = {cv::IMWRITE_JPEG_QUALITY, 95};
    encoded = cv::imencode(LowerExtension(path), AsMat(image), bytes, params);
  } catch (const cv::Exception&) {
    encoded = false;
  }
  if (!encoded) throw std::runtime_error("cannot encode image: " + path.string());

  const fs::path partial = PartialPath(path);
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(partial, ec);
      throw std::runtime_error("cannot write image: " + path.string());
    }
  }
  CommitPartial(partial, path);
}

}  // namespace avp::video
