// dlib's frontal face detector kept decoded in the user's cache folder: written on the first
// load, read on the next, decoded again when the file is damaged, and the same detector (byte for
// byte in dlib's serialisation) whichever way it came.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/detection/dlib_interop.h"

namespace avp::detection {
namespace {

namespace fs = std::filesystem;

std::string Serialised(const dlib::frontal_face_detector& detector) {
  std::ostringstream out;
  dlib::serialize(detector, out);
  return out.str();
}

TEST(DetectorCache, WrittenOnceThenReadAndRebuiltWhenDamaged) {
  testing::TempDir dir;
  ::setenv("AVP_CACHE_DIR", dir.path().c_str(), 1);
  const std::string reference = Serialised(dlib::get_frontal_face_detector());

  EXPECT_EQ(Serialised(LoadFrontalFaceDetector()), reference);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir.path())) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_NE(files[0].filename().string().find("frontal_face_detector"), std::string::npos);
  const auto size = fs::file_size(files[0]);
  EXPECT_EQ(Serialised(LoadFrontalFaceDetector()), reference);  // from the file

  {  // one flipped byte in the middle: the digest no longer matches
    std::fstream f(files[0], std::ios::binary | std::ios::in | std::ios::out);
    f.seekg(static_cast<std::streamoff>(size / 2));
    const char c = static_cast<char>(f.get());
    f.seekp(static_cast<std::streamoff>(size / 2));
    f.put(static_cast<char>(c ^ 0x40));
  }
  EXPECT_EQ(Serialised(LoadFrontalFaceDetector()), reference);
  fs::resize_file(files[0], 3);
  EXPECT_EQ(Serialised(LoadFrontalFaceDetector()), reference);
  EXPECT_EQ(fs::file_size(files[0]), size);  // written again, whole
  ::unsetenv("AVP_CACHE_DIR");
}

}  // namespace
}  // namespace avp::detection
