// The design of section 4.1.3: manifest checks, reproducible randomisation, block contents and
// counts, balanced group assignment.
#include "avpuppet/experiment/design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/experiment/manifest.h"
#include "avpuppet/experiment/placeholder_manifest.h"

namespace avp::experiment {
namespace {

using avp::testing::ErrorOf;

// The paper's design: 3 vowels x 5 consonants x 2 items x 4 SNRs x 4 modalities.
PlaceholderDesign PaperDesign() {
  return {{"a", "i", "u"},
          {"b", "d", "g", "v", "z"},
          {"1", "2"},
          {"", "-6", "-12", "-18"},
          {"HAO", "HAV", "AAO", "AAV"}};
}

class DesignTest : public ::testing::Test {
 protected:
  Manifest Read(const PlaceholderDesign& design) {
    return ReadManifest(WritePlaceholderManifest(dir_.path(), design));
  }
  avp::testing::TempDir dir_;
};

TEST_F(DesignTest, ReadsTheManifestWithItsAlternatives) {
  const Manifest m = Read(PaperDesign());
  EXPECT_EQ(m.stimuli.size(), 3u * 5 * 2 * 4 * 4);
  EXPECT_EQ(m.dir, dir_.path());
  EXPECT_EQ(VowelsOf(m.stimuli), (std::vector<std::string>{"a", "i", "u"}));
  EXPECT_EQ(ConsonantsOf(m.stimuli, "u"), (std::vector<std::string>{"b", "d", "g", "v", "z"}));
  EXPECT_EQ(ChoiceLabel("u", "b"), "/uBu/");
  EXPECT_EQ(m.stimuli[0].item, "aba_1");
  EXPECT_EQ(SnrCell(m.stimuli[0].snr), "");
  EXPECT_EQ(SnrCell(m.stimuli[4].snr), "-6");
}

TEST_F(DesignTest, ManifestErrorsNameTheLine) {
  const auto write = [&](const std::string& rows) {
    std::ofstream(dir_ / "m.csv") << "file,item,consonant,vowel,modality,snr_db,speaker\n" << rows;
    return (dir_ / "m.csv");
  };
  std::ofstream(dir_ / "x.mp4") << "x";
  const std::string name = (dir_ / "m.csv").string();
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("x.mp4,aba,b,a,HXV,,\n")); }),
            name + ":2: modality must be HAO, HAV, AAO or AAV, not 'HXV'");
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("x.mp4,aba,b,a,HAV,,\nx.mp4,aba,b,a,HAV,loud,\n")); }),
            name + ":3: bad value 'loud' in column 'snr_db'");
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("y.mp4,aba,b,a,HAV,-6,\n")); }),
            name + ":2: no such file " + (dir_ / "y.mp4").string());
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("../x.mp4,aba,b,a,HAV,-6,\n")); }),
            name + ":2: file '../x.mp4' is not inside the manifest's folder");
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("x.mp4,aba,b,a,HAV,-6,\nx.mp4,aba,b,a,HAV,-6,\n")); }),
            name + ":3: a second stimulus for HAV aba at snr '-6'");
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("x.mp4,,b,a,HAV,-6,\n")); }), name + ":2: empty item");
  EXPECT_EQ(ErrorOf([&] { ReadManifest(write("")); }), name + ": no stimuli");
  EXPECT_NE(ErrorOf([&] { ReadManifest(write("x.mp4,aba,b,a,HAV,-6\n")); }).find(name + ":2:"),
            std::string::npos);
}

TEST(GroupTest, ParsesGroupSpecs) {
  EXPECT_EQ(ParseGroup("human=HAO,HAV"), (Group{"human", {Modality::kHAO, Modality::kHAV}}));
  EXPECT_EQ(ParseGroup("all=AAV"), (Group{"all", {Modality::kAAV}}));
  for (const char* bad :
       {"human", "=HAO", "human=", "human=HAO,", "human=HAO,HAO", "h m=HAO", "human=XYZ"})
    EXPECT_THROW(ParseGroup(bad), std::invalid_argument) << bad;
}

TEST(RandomTest, IsReproducibleAndUniform) {
  Random a(42), b(42), c(43);
  std::vector<std::uint64_t> xs, ys, zs;
  for (int i = 0; i < 100; ++i)
    xs.push_back(a.Next()), ys.push_back(b.Next()), zs.push_back(c.Next());
  EXPECT_EQ(xs, ys);
  EXPECT_NE(xs, zs);
  std::vector<int> counts(5, 0);
  Random r(7);
  for (int i = 0; i < 50000; ++i) ++counts[r.Below(5)];
  for (int count : counts) EXPECT_NEAR(count, 10000, 400);  // > 4 sigma
}

TEST(AssignGroupTest, FillsTheSmallestGroupAndDrawsTies) {
  EXPECT_EQ(AssignGroup({3, 2}, 1), 1u);
  EXPECT_NE(AssignGroup({2, 5, 2}, 1), 1u);
  std::map<std::size_t, int> chosen;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) ++chosen[AssignGroup({4, 4}, seed)];
  EXPECT_GT(chosen[0], 400);
  EXPECT_GT(chosen[1], 400);
  EXPECT_EQ(AssignGroup({4, 4}, 99), AssignGroup({4, 4}, 99));
  // 25 participants in turn, as the paper's 12 + 13: never more than one apart.
  std::vector<int> counts(2, 0);
  for (std::uint64_t p = 0; p < 25; ++p) {
    ++counts[AssignGroup(counts, p * 7919)];
    EXPECT_LE(std::abs(counts[0] - counts[1]), 1);
  }
}

TEST_F(DesignTest, BlocksHoldEveryConditionRepeatedInARandomOrder) {
  const Manifest m = Read(PaperDesign());
  const DesignOptions options;  // 2 repetitions, 3 practice trials
  const Group human = DefaultGroups()[0];
  const std::vector<PlannedTrial> plan = PlanSession(m.stimuli, human, options, 12345);

  ASSERT_EQ(plan.size(), 3u + 3 * 160);  // paper: 160 = 4 x 2 x 5 x 2 x 2 per block
  std::map<int, std::vector<const PlannedTrial*>> blocks;
  for (const PlannedTrial& t : plan) blocks[t.block].push_back(&t);
  ASSERT_EQ(blocks.size(), 4u);
  EXPECT_EQ(blocks[0].size(), 3u);
  std::set<std::string> block_vowels;
  for (int b = 1; b <= 3; ++b) {
    const auto& trials = blocks[b];
    ASSERT_EQ(trials.size(), 4u * 2 * 5 * 2 * 2);
    std::map<int, int> presentations;
    for (std::size_t i = 0; i < trials.size(); ++i) {
      const Stimulus& s = m.stimuli[static_cast<std::size_t>(trials[i]->stimulus)];
      EXPECT_EQ(trials[i]->trial, static_cast<int>(i) + 1);
      EXPECT_EQ(s.vowel, trials[i]->block_vowel);
      EXPECT_TRUE(s.modality == Modality::kHAO || s.modality == Modality::kHAV)
          << ModalityName(s.modality);
      ++presentations[trials[i]->stimulus];
    }
    EXPECT_EQ(presentations.size(), 80u);  // every HAO/HAV stimulus of the vowel ...
    for (const auto& [stimulus, n] : presentations) EXPECT_EQ(n, 2) << stimulus;  // ... twice
    block_vowels.insert(trials[0]->block_vowel);
    // Shuffled: the order is not the manifest's.
    std::vector<int> order;
    for (const PlannedTrial* t : trials) order.push_back(t->stimulus);
    EXPECT_FALSE(std::is_sorted(order.begin(), order.end()));
  }
  EXPECT_EQ(block_vowels.size(), 3u);
  for (const PlannedTrial* t : blocks[0]) {
    const Stimulus& s = m.stimuli[static_cast<std::size_t>(t->stimulus)];
    EXPECT_TRUE(s.modality == Modality::kHAO || s.modality == Modality::kHAV);
  }
}

std::vector<int> Order(const std::vector<PlannedTrial>& plan) {
  std::vector<int> order;
  for (const PlannedTrial& t : plan) order.push_back(t.stimulus);
  return order;
}

TEST_F(DesignTest, TheSeedReproducesTheSession) {
  const Manifest m = Read(PaperDesign());
  const DesignOptions options;
  const Group avatar = DefaultGroups()[1];
  EXPECT_EQ(Order(PlanSession(m.stimuli, avatar, options, 7)),
            Order(PlanSession(m.stimuli, avatar, options, 7)));
  EXPECT_NE(Order(PlanSession(m.stimuli, avatar, options, 7)),
            Order(PlanSession(m.stimuli, avatar, options, 8)));
  // Block order varies between participants: over 30 seeds, several of the 6 orders occur.
  std::set<std::string> block_orders;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    std::string order;
    for (const PlannedTrial& t : PlanSession(m.stimuli, avatar, options, seed))
      if (t.trial == 1 && t.block > 0) order += t.block_vowel;
    EXPECT_EQ(order.size(), 3u);
    block_orders.insert(order);
  }
  EXPECT_GE(block_orders.size(), 4u);
}

TEST_F(DesignTest, CountsFollowTheOptions) {
  PlaceholderDesign small{{"a", "i"}, {"b", "d", "g"}, {"1"}, {"", "-6"}, {"HAV", "AAV"}};
  const Manifest m = Read(small);
  DesignOptions options{
      .groups = {{"av", {Modality::kHAV, Modality::kAAV}}}, .repetitions = 3, .practice = 0};
  const std::vector<PlannedTrial> plan = PlanSession(m.stimuli, options.groups[0], options, 1);
  EXPECT_EQ(plan.size(), 2u * (2 * 2 * 3 * 1 * 3));
  EXPECT_EQ(plan.front().block, 1);
  EXPECT_EQ(options.Check(m), "");
  options.groups = {{"human", {Modality::kHAO}}};
  EXPECT_EQ(options.Check(m), "group 'human': the manifest has no HAO stimulus");
  options.groups = {{"h", {Modality::kHAV}}, {"a", {Modality::kAAV}}};
  options.repetitions = 0;
  EXPECT_EQ(options.Check(m), "repetitions must be in 1..100, not 0");
}

}  // namespace
}  // namespace avp::experiment
