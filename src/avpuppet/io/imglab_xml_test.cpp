#include "avpuppet/io/imglab_xml.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "avpuppet/io/test_util.h"

namespace avp::io {
namespace {

using testing::TempDir;
using testing::WriteText;

// `count` parts named by `name(i)` at (1000 + i, 2000 + 2 i).
template <typename Name>
std::string Parts(int count, Name name) {
  std::string xml;
  for (int i = 0; i < count; ++i) {
    xml += "<part name='" + name(i) + "' x='" + std::to_string(1000 + i) + "' y='" +
           std::to_string(2000 + 2 * i) + "'/>\n";
  }
  return xml;
}

std::string Padded(int i) { return (i < 10 ? "0" : "") + std::to_string(i); }
std::string Plain(int i) { return std::to_string(i); }

std::string Dataset(const std::string& images) {
  return "<?xml version='1.0' encoding='ISO-8859-1'?>\n<dataset>\n<name>t</name>\n<images>\n" +
         images + "</images>\n</dataset>\n";
}

std::string ErrorOf(const std::filesystem::path& path) {
  try {
    ReadImglabXml(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ImglabXml, ReadsBoxesPartsAndResolvesImagePaths) {
  TempDir dir;
  WriteText(dir / "set.xml", Dataset("<image file='img/a.jpg'>\n"
                                     "<box top='10' left='20' width='30' height='40'>\n" +
                                     Parts(68, Padded) +
                                     "</box>\n"
                                     "<box top='1' left='2' width='3' height='4'>\n" +
                                     Parts(68, Plain) +
                                     "</box>\n"
                                     "</image>\n"
                                     "<image file='b.png'>\n"
                                     "</image>\n"));
  const std::vector<ImglabImage> images = ReadImglabXml(dir / "set.xml");
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].file, dir / "img/a.jpg");
  EXPECT_EQ(images[1].file, dir / "b.png");
  EXPECT_TRUE(images[1].faces.empty());
  ASSERT_EQ(images[0].faces.size(), 2u);

  const ImglabFace& padded = images[0].faces[0];
  EXPECT_EQ(padded.box, (Box{20, 10, 30, 40}));
  ASSERT_TRUE(padded.landmarks.has_value());
  // Indices come from the names, not the order of the map: "10" sorts before "2".
  for (int i = 0; i < kLandmarkCount; ++i) {
    EXPECT_EQ((*padded.landmarks)[i], (Point2{1000.0 + i, 2000.0 + 2 * i})) << i;
  }
  const ImglabFace& plain = images[0].faces[1];
  EXPECT_EQ(plain.box, (Box{2, 1, 3, 4}));
  ASSERT_TRUE(plain.landmarks.has_value());
  EXPECT_EQ(*plain.landmarks, *padded.landmarks);
}

TEST(ImglabXml, BoxesWithoutSixtyEightIndexedPartsHaveNoLandmarks) {
  TempDir dir;
  const auto other = [](int i) { return i == 67 ? std::string("nose") : Padded(i); };
  const auto beyond = [](int i) { return std::to_string(i + 1); };  // 1..68
  WriteText(dir / "set.xml",
            Dataset("<image file='a.jpg'>\n"
                    "<box top='0' left='0' width='9' height='9'/>\n"
                    "<box top='0' left='0' width='9' height='9'>\n" +
                    Parts(67, Padded) + "</box>\n<box top='0' left='0' width='9' height='9'>\n" +
                    Parts(68, other) + "</box>\n<box top='0' left='0' width='9' height='9'>\n" +
                    Parts(68, beyond) + "</box>\n</image>\n"));
  const std::vector<ImglabImage> images = ReadImglabXml(dir / "set.xml");
  ASSERT_EQ(images.size(), 1u);
  ASSERT_EQ(images[0].faces.size(), 4u);
  for (const ImglabFace& face : images[0].faces) {
    EXPECT_EQ(face.box, (Box{0, 0, 9, 9}));
    EXPECT_FALSE(face.landmarks.has_value());
  }
}

TEST(ImglabXml, IgnoredBoxesAreNotFaces) {
  TempDir dir;
  WriteText(dir / "set.xml", Dataset("<image file='a.jpg'>\n"
                                     "<box top='5' left='6' width='7' height='8'/>\n"
                                     "<box top='1' left='1' width='2' height='2' ignore='1'/>\n"
                                     "</image>\n"));
  const std::vector<ImglabImage> images = ReadImglabXml(dir / "set.xml");
  ASSERT_EQ(images.size(), 1u);
  ASSERT_EQ(images[0].faces.size(), 1u);
  EXPECT_EQ(images[0].faces[0].box, (Box{6, 5, 7, 8}));
}

TEST(ImglabXml, MissingFileThrowsNamingIt) {
  TempDir dir;
  const std::string message = ErrorOf(dir / "absent.xml");
  EXPECT_NE(message.find("absent.xml"), std::string::npos) << message;
}

TEST(ImglabXml, MalformedXmlThrowsNamingTheFile) {
  TempDir dir;
  const std::string cases[] = {
      "<dataset><images><image file='a.jpg'><box top='1' left='2'",  // truncated
      "<dataset><images><image file='a.jpg'><box top='x' left='2' width='3' height='4'/>"
      "</image></images></dataset>",  // not a number
      "this is not xml",
  };
  for (const std::string& text : cases) {
    WriteText(dir / "bad.xml", text);
    const std::string message = ErrorOf(dir / "bad.xml");
    EXPECT_NE(message.find("bad.xml"), std::string::npos) << text << ": '" << message << "'";
  }
}

// Found by the imglab_xml fuzzer (testdata/fuzz/imglab_xml-regressions/): dlib's parser echoes
// the bad attribute, control bytes and all, and the message was copied whole.
TEST(ImglabXml, AParseErrorIsOneLineWhateverTheFileHolds) {
  TempDir dir;
  WriteText(dir / "bad.xml",
            "<dataset><images><image file='a.jpg'><box top='1\x15\n0' left='2' width='3' "
            "height='4'/></image></images></dataset>");
  const std::string message = ErrorOf(dir / "bad.xml");
  EXPECT_NE(message.find("bad.xml"), std::string::npos) << message;
  EXPECT_EQ(message.find_first_of("\x15\n\r"), std::string::npos) << message;
  EXPECT_NE(message.find("\\x15"), std::string::npos) << message;
}

// Found by the imglab_xml fuzzer: dlib's parser reads out of bounds on an empty processing
// instruction; the file is refused before it gets there.
TEST(ImglabXml, AnEmptyProcessingInstructionIsRefused) {
  TempDir dir;
  WriteText(dir / "pi.xml", "<dataset>\n<images>\n<?>\n</images></dataset>");
  const std::string message = ErrorOf(dir / "pi.xml");
  EXPECT_NE(message.find("pi.xml:3: cannot parse imglab XML: '<?>'"), std::string::npos) << message;
}

}  // namespace
}  // namespace avp::io
