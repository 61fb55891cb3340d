#include "avpuppet/core/face_controls.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace avp {
namespace {

template <class Controls, std::size_t N>
std::vector<std::string> Names(const std::array<Channel<Controls>, N>& channels) {
  std::vector<std::string> names;
  for (const auto& channel : channels) names.emplace_back(channel.name);
  return names;
}

TEST(FaceControls, ChannelsAreTheFilesColumnsInOrder) {
  EXPECT_EQ(Names(Eyelids::kChannels), (std::vector<std::string>{"eyelid_l", "eyelid_r"}));
  EXPECT_EQ(Names(TongueShape::kChannels),
            (std::vector<std::string>{"tongue_tb", "tongue_td", "tongue_ttv", "tongue_tth"}));
  EXPECT_EQ(Names(Tongue::kChannels),
            (std::vector<std::string>{"tongue_jh", "tongue_tb", "tongue_td", "tongue_ttv",
                                      "tongue_tth"}));
}

TEST(FaceControls, ChannelsReachEveryMemberOnce) {
  Tongue t;
  double value = 1.0;
  for (const auto& [member, name] : Tongue::kChannels) t.*member = value++;
  EXPECT_EQ(t, (Tongue{1, 2, 3, 4, 5}));
  Eyelids e;
  for (const auto& [member, name] : Eyelids::kChannels) e.*member = value++;
  EXPECT_EQ(e, (Eyelids{6, 7}));
}

TEST(FaceControls, TongueIsTheJawPlusTheShape) {
  const TongueShape shape{0.5, -1.0, 2.0, -2.5};
  const Tongue t = Tongue::Of(1.5, shape);
  EXPECT_EQ(t, (Tongue{1.5, 0.5, -1.0, 2.0, -2.5}));
  EXPECT_EQ(t.Shape(), shape);
}

}  // namespace
}  // namespace avp
