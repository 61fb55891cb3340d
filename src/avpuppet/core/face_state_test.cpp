#include "avpuppet/core/face_state.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

namespace avp {
namespace {

TEST(FaceState, FiftyTwoDistinctArkitNamesInAlphabeticalOrder) {
  const std::set<std::string_view> distinct(kBlendshapeNames.begin(), kBlendshapeNames.end());
  EXPECT_EQ(distinct.size(), 52u);
  EXPECT_TRUE(std::is_sorted(kBlendshapeNames.begin(), kBlendshapeNames.end()));
  EXPECT_EQ(BlendshapeName(Blendshape::kBrowDownLeft), "browDownLeft");
  EXPECT_EQ(BlendshapeName(Blendshape::kJawOpen), "jawOpen");
  EXPECT_EQ(BlendshapeName(Blendshape::kMouthClose), "mouthClose");
  EXPECT_EQ(BlendshapeName(Blendshape::kEyeBlinkRight), "eyeBlinkRight");
  EXPECT_EQ(BlendshapeName(Blendshape::kTongueOut), "tongueOut");
}

TEST(FaceState, NamesFindTheirBlendshape) {
  for (int i = 0; i < kBlendshapeCount; ++i) {
    const auto found = FindBlendshape(kBlendshapeNames[std::size_t(i)]);
    ASSERT_TRUE(found.has_value()) << kBlendshapeNames[std::size_t(i)];
    EXPECT_EQ(static_cast<int>(*found), i);
  }
  EXPECT_FALSE(FindBlendshape("eyeBlink_L").has_value());  // ICT's spelling is not ARKit's
  EXPECT_FALSE(FindBlendshape("JawOpen").has_value());
  EXPECT_FALSE(FindBlendshape("").has_value());
}

TEST(FaceState, IndexedByBlendshape) {
  FaceState state;
  state[Blendshape::kJawOpen] = 0.4;
  state[Blendshape::kMouthClose] = 0.4;
  EXPECT_EQ(state.blendshapes[24], 0.4);
  EXPECT_EQ(state.blendshapes[26], 0.4);
  FaceState other = state;
  EXPECT_EQ(other, state);
  other.left_eye.yaw = 0.1;
  EXPECT_NE(other, state);
}

}  // namespace
}  // namespace avp
