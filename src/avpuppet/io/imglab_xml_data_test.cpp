// ReadImglabXml on the dlib example datasets in the shared data folder.
#include <gtest/gtest.h>

#include <string>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/io/imglab_xml.h"
#include "avpuppet/io/test_util.h"

namespace avp::io {
namespace {

namespace fs = std::filesystem;

std::ptrdiff_t Count(const std::string& text, const std::string& what) {
  std::ptrdiff_t n = 0;
  for (std::size_t pos = text.find(what); pos != std::string::npos;
       pos = text.find(what, pos + 1)) {
    ++n;
  }
  return n;
}

// The value of attribute `name` in the first tag that starts with `tag` (e.g. "<part name='30'"),
// found by plain text search so it is independent of the XML parser under test. (std::regex is
// avoided: GCC 12 warns inside it under the sanitizers.)
std::string Attribute(const std::string& text, const std::string& tag, const std::string& name) {
  const std::size_t start = text.find(tag);
  if (start == std::string::npos) return "";
  const std::size_t end = text.find('>', start);
  const std::size_t at = text.find(" " + name + "='", start);
  if (at == std::string::npos || at > end) return "";
  const std::size_t value = at + name.size() + 3;
  return text.substr(value, text.find('\'', value) - value);
}

class ImglabXmlData : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::optional<fs::path> data = avp::FindDataDir();
    if (!data) {
      GTEST_SKIP() << "shared data folder not found (set AVP_DATA_DIR or place it at "
                      "../shared/data beside the source tree)";
    }
    folder_ = *data / "landmark_formats" / "dlib_xml";
  }
  fs::path folder_;
};

TEST_F(ImglabXmlData, ImageAndFaceCountsMatchTheFiles) {
  struct Expected {
    const char* file;
    std::size_t images;
    std::size_t faces;
  };
  for (const Expected& e : {Expected{"training_with_face_landmarks.xml", 4, 18},
                            Expected{"testing_with_face_landmarks.xml", 5, 25}}) {
    SCOPED_TRACE(e.file);
    const std::string text = testing::ReadText(folder_ / e.file);
    // The expected counts are also what a plain text count of the tags gives.
    ASSERT_EQ(Count(text, "<image "), static_cast<std::ptrdiff_t>(e.images));
    ASSERT_EQ(Count(text, "<box "), static_cast<std::ptrdiff_t>(e.faces));

    const std::vector<ImglabImage> images = ReadImglabXml(folder_ / e.file);
    ASSERT_EQ(images.size(), e.images);
    std::size_t faces = 0;
    for (const ImglabImage& image : images) {
      EXPECT_EQ(image.file.parent_path(), folder_);
      EXPECT_TRUE(fs::is_regular_file(image.file)) << image.file;
      for (const ImglabFace& face : image.faces) {
        ++faces;
        EXPECT_FALSE(face.box.Empty());
        EXPECT_TRUE(face.landmarks.has_value()) << "every face has 68 parts named 00..67";
      }
    }
    EXPECT_EQ(faces, e.faces);
  }
}

TEST_F(ImglabXmlData, FirstFaceMatchesTheRawXml) {
  const fs::path path = folder_ / "training_with_face_landmarks.xml";
  const std::string text = testing::ReadText(path);
  const std::string file = Attribute(text, "<image ", "file");
  const std::string box_tag = "<box ";
  const Box box{
      std::stod(Attribute(text, box_tag, "left")), std::stod(Attribute(text, box_tag, "top")),
      std::stod(Attribute(text, box_tag, "width")), std::stod(Attribute(text, box_tag, "height"))};
  const Point2 part30{std::stod(Attribute(text, "<part name='30'", "x")),
                      std::stod(Attribute(text, "<part name='30'", "y"))};

  const std::vector<ImglabImage> images = ReadImglabXml(path);
  ASSERT_FALSE(images.empty());
  ASSERT_FALSE(images[0].faces.empty());
  EXPECT_EQ(images[0].file, folder_ / file);
  const ImglabFace& face = images[0].faces[0];
  EXPECT_EQ(face.box, box);
  ASSERT_TRUE(face.landmarks.has_value());
  EXPECT_EQ((*face.landmarks)[30], part30);

  // The same values, written out, as a check on the text search itself.
  EXPECT_EQ(images[0].file.filename(), "2007_007763.jpg");
  EXPECT_EQ(face.box, (Box{194, 90, 37, 37}));
  EXPECT_EQ((*face.landmarks)[0], (Point2{201, 107}));
  EXPECT_EQ((*face.landmarks)[30], (Point2{208, 114}));
}

}  // namespace
}  // namespace avp::io
