// Choosing and posing the avatar a job draws: the built-in head, a glTF file (made here), the
// default where the data folder has no ICT face, and files that are not avatars.
#include "avpuppet/puppet/avatar_rig.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/gltf/testing/glb_builder.h"

namespace avp::puppet {
namespace {

// The quad whose targets are named for two of the blendshapes the speaker drives.
std::filesystem::path JawAndBlinkQuad(const testing::TempDir& dir) {
  gltf::testing::GlbBuilder b = gltf::testing::QuadWithTargets();
  b.json["meshes"][0]["extras"]["targetNames"] = {"jawOpen", "eyeBlinkLeft", "tongueOut"};
  b.json["meshes"][0].erase("weights");
  const std::filesystem::path file = dir / "jaw-blink.glb";
  b.WriteGlb(file);
  return file;
}

// Sets an environment variable for the scope of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_.empty())
      ::unsetenv(name_);
    else
      ::setenv(name_, old_.c_str(), 1);
  }

 private:
  const char* name_;
  std::string old_;
};

TEST(AvatarRig, BuiltinIsTheBuiltInHead) {
  const AvatarChoice choice = ChooseAvatar("builtin");
  EXPECT_TRUE(choice.builtin());
  EXPECT_EQ(choice.name, "built-in head");
  EXPECT_TRUE(choice.notice.empty());
  const auto rig = AvatarRig::Create(choice);
  const render::Scene scene = rig->Pose(FaceState{}, SceneOptions{}, 320, 256);
  EXPECT_EQ(scene.items.size(), 7u);  // tongue, teeth, eyes, neck, lids, brows, skin
}

TEST(AvatarRig, AGltfFileIsLoadedOnceAndNamesWhatItCannotShow) {
  testing::TempDir dir;
  const AvatarChoice choice = ChooseAvatar(JawAndBlinkQuad(dir).string());
  ASSERT_FALSE(choice.builtin());
  EXPECT_EQ(choice.name, "jaw-blink.glb");
  // jawOpen and eyeBlinkLeft have targets; tongueOut has one too, but nothing drives it.
  EXPECT_NE(choice.notice.find("17 of the 19"), std::string::npos) << choice.notice;
  EXPECT_NE(choice.notice.find("mouthClose"), std::string::npos);
  EXPECT_EQ(choice.notice.find("jawOpen"), std::string::npos);
  EXPECT_EQ(choice.notice.find("eyeBlinkLeft"), std::string::npos);

  // Two rigs of one choice pose independently: the jaw target moves only its rig's vertex 2.
  const auto a = AvatarRig::Create(choice);
  const auto b = AvatarRig::Create(choice);
  FaceState open;
  open[Blendshape::kJawOpen] = 1.0;
  const render::Scene sa = a->Pose(open, SceneOptions{}, 320, 256);
  const render::Scene sb = b->Pose(FaceState{}, SceneOptions{}, 320, 256);
  ASSERT_EQ(sa.items.size(), 1u);
  ASSERT_EQ(sb.items.size(), 1u);
  EXPECT_NEAR(sa.items[0].mesh->vertices[2].position[2], 1.0f, 1e-6f);
  EXPECT_NEAR(sb.items[0].mesh->vertices[2].position[2], 0.0f, 1e-6f);
}

TEST(AvatarRig, WithoutTheIctFaceTheDefaultIsTheBuiltInHeadWithANotice) {
  testing::TempDir dir;  // a data folder without avatars/
  const ScopedEnv data("AVP_DATA_DIR", dir.path().string());
  const ScopedEnv lenient("AVP_REQUIRE_DATA", "0");
  const AvatarChoice choice = ChooseAvatar("");
  EXPECT_TRUE(choice.builtin());
  EXPECT_NE(choice.notice.find("ict-face.glb"), std::string::npos) << choice.notice;
  EXPECT_NE(choice.notice.find("built-in head"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { ChooseAvatar("ict"); }).find("no avatars/ict-face/ict-face.glb"),
            std::string::npos);
}

TEST(AvatarRig, FilesThatAreNotAvatarsFailInOneLineNamingTheFile) {
  testing::TempDir dir;
  const std::string missing = (dir / "none.glb").string();
  EXPECT_EQ(testing::ErrorOf([&] { ChooseAvatar(missing); }),
            "--avatar " + missing + ": no such file");
  const std::string text = (dir / "text.glb").string();
  std::ofstream(text) << "not a glTF file";
  const std::string error = testing::ErrorOf([&] { ChooseAvatar(text); });
  EXPECT_NE(error.find("text.glb"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

}  // namespace
}  // namespace avp::puppet
