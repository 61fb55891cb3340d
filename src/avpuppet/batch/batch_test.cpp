// The batch's manifest checks, its plan (steps, dependencies, shards) and its state database's
// resume rules, on small files written by the tests (no video is decoded).
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "avpuppet/batch/manifest.h"
#include "avpuppet/batch/plan.h"
#include "avpuppet/batch/state_db.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::batch {
namespace {

void Write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A manifest of `rows` ("path,speaker[,...]" lines after `header`), every path a file made here.
std::filesystem::path ManifestOf(const testing::TempDir& dir, const std::string& header,
                                 const std::vector<std::string>& rows) {
  std::string text = header + "\n";
  for (const std::string& r : rows) {
    text += r + "\n";
    const std::string path = r.substr(0, r.find(','));
    if (!path.empty() && path.find("missing") == std::string::npos) Write(dir / path, "x");
  }
  Write(dir / "manifest.csv", text);
  return dir / "manifest.csv";
}

std::string ErrorOf(const std::filesystem::path& csv) {
  try {
    ReadManifest(csv);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(BatchManifest, KeepsLabelsAndNamesOutputsByTheVideo) {
  testing::TempDir dir;
  const Manifest m =
      ReadManifest(ManifestOf(dir, "path,snr,speaker", {"a.mpg,-6,s1", "b.mp4,0,s2"}));
  ASSERT_EQ(m.recordings.size(), 2u);
  EXPECT_EQ(m.label_columns, std::vector<std::string>{"snr"});
  EXPECT_EQ(m.recordings[0].name, "a");
  EXPECT_EQ(m.recordings[0].path, dir / "a.mpg");
  EXPECT_EQ(m.recordings[1].speaker, "s2");
  EXPECT_EQ(m.recordings[1].line, 3);
  EXPECT_EQ(m.recordings[1].labels.at(0), (std::pair<std::string, std::string>{"snr", "0"}));
}

TEST(BatchManifest, EveryBadRowIsReportedWithItsLineBeforeAnyWork) {
  testing::TempDir dir;
  Write(dir / "other", "");
  std::filesystem::create_directory(dir / "sub");
  Write(dir / "sub" / "a.mpg", "x");
  const std::string error = ErrorOf(ManifestOf(
      dir, "path,speaker",
      {"a.mpg,s1", "missing.mpg,s1", "b.mpg,", "sub/a.mpg,s2", "c d.mpg,s1", "e.mpg,s3"}));
  EXPECT_NE(error.find("4 bad rows"), std::string::npos) << error;
  EXPECT_NE(error.find("manifest.csv:3: '"), std::string::npos) << error;  // missing
  EXPECT_NE(error.find("is not a file"), std::string::npos) << error;
  EXPECT_NE(error.find("manifest.csv:4: empty cell in column 'speaker'"), std::string::npos)
      << error;
  EXPECT_NE(error.find("manifest.csv:5: name 'a' is line 2's too"), std::string::npos) << error;
  EXPECT_NE(error.find("manifest.csv:6: name 'c d'"), std::string::npos) << error;
  EXPECT_EQ(error.find("manifest.csv:7"), std::string::npos) << error;
  // A missing column: one line.
  EXPECT_NE(ErrorOf(ManifestOf(dir, "video,speaker", {"a.mpg,s1"})).find("missing column 'path'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(ManifestOf(dir, "path,speaker", {})).find("no recordings"), std::string::npos);
  // A name column tells two videos of one file name apart.
  EXPECT_EQ(ErrorOf(ManifestOf(dir, "path,speaker,name", {"a.mpg,s1,one", "sub/a.mpg,s1,two"})),
            "");
}

TEST(BatchPlan, ModelsComeAfterTheirSpeakersTracksAndBeforeTheirParams) {
  testing::TempDir dir;
  const Manifest m =
      ReadManifest(ManifestOf(dir, "path,speaker", {"a.mpg,s1", "b.mpg,s2", "c.mpg,s1"}));
  PlanOptions o;
  o.steps = ParseSteps("puppet,track,params");
  EXPECT_EQ(o.steps, (std::vector<StepName>{"track", "params", "puppet"}));
  o.out = dir / "out";
  o.step_args["puppet"] = {"--avatar", "builtin"};
  const std::vector<Item> plan = PlanBatch(m, o);
  ASSERT_EQ(plan.size(), 3u + 2u + 3u + 3u);
  std::map<std::string, const Item*> by_id;
  std::map<std::string, std::size_t> order;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    by_id[plan[i].id] = &plan[i];
    order[plan[i].id] = i;
  }
  const Item& model = *by_id.at("model/s1");
  EXPECT_EQ(model.after, (std::vector<std::string>{"track/a", "track/c"}));
  EXPECT_EQ(model.args.at(1), (dir / "out" / "track" / "a.csv").string());  // from the CSVs
  EXPECT_EQ(model.videos.size(), 2u);
  const Item& params = *by_id.at("params/c");
  EXPECT_EQ(params.after, (std::vector<std::string>{"model/s1", "track/c"}));
  EXPECT_EQ(params.output, dir / "out" / "params" / "c.csv");
  const Item& puppet = *by_id.at("puppet/b");
  EXPECT_EQ(puppet.after, (std::vector<std::string>{"model/s2"}));
  EXPECT_EQ(puppet.args.back(), "builtin");
  for (const Item& item : plan)
    for (const std::string& dep : item.after) EXPECT_LT(order.at(dep), order.at(item.id));
  // Without the track step the model reads the videos.
  o.steps = ParseSteps("params");
  const std::vector<Item> untracked = PlanBatch(m, o);
  EXPECT_EQ(untracked.size(), 2u + 3u);
  EXPECT_EQ(untracked.front().args.at(1), (dir / "a.mpg").string());
  EXPECT_THROW(ParseSteps("track,fit"), std::invalid_argument);
  EXPECT_THROW(ParseSteps("track,track"), std::invalid_argument);
  EXPECT_THROW(ParseSteps(""), std::invalid_argument);
}

TEST(BatchPlan, ShardsShareOutEveryItemOnceAndKeepSpeakersWhole) {
  testing::TempDir dir;
  std::vector<std::string> rows;
  for (int i = 0; i < 12; ++i)
    rows.push_back("v" + std::to_string(i) + ".mpg,speaker" + std::to_string(i % 5));
  const Manifest m = ReadManifest(ManifestOf(dir, "path,speaker", rows));
  for (const std::string steps : {"track", "track,params"}) {
    PlanOptions o;
    o.steps = ParseSteps(steps);
    o.out = dir / "out";
    const std::size_t all = PlanBatch(m, o).size();
    std::multiset<std::string> seen;
    for (int k = 1; k <= 3; ++k) {
      o.shard = {k, 3};
      std::set<std::string> speakers;
      for (const Item& item : PlanBatch(m, o)) {
        seen.insert(item.id);
        speakers.insert(item.speaker);
      }
      // With a model, a shard holds whole speakers: 5 speakers in 3 shards, 2, 2 and 1.
      if (steps != std::string("track")) {
        EXPECT_EQ(speakers.size(), k < 3 ? 2u : 1u);
      }
    }
    EXPECT_EQ(seen.size(), all);
    EXPECT_EQ(std::set<std::string>(seen.begin(), seen.end()).size(), all);  // each once
  }
  EXPECT_EQ(ParseShard("2/7").k, 2);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "2/3x"})
    EXPECT_THROW(ParseShard(bad), std::invalid_argument) << bad;
}

TEST(BatchStateDb, ARunResumesWhatWasNotDoneAndRedoesWhatChanged) {
  testing::TempDir dir;
  const Manifest m = ReadManifest(ManifestOf(dir, "path,speaker", {"a.mpg,s1", "b.mpg,s1"}));
  PlanOptions o;
  o.steps = {"track"};
  o.out = dir / "out";
  std::filesystem::create_directories(dir / "out" / "track");
  const std::vector<Item> plan = PlanBatch(m, o);
  {
    StateDb db(dir / "state.sqlite");
    EXPECT_EQ(db.Sync(plan, false), 0);
    db.SetRunning("track/a");
    Write(plan[0].output, "done");
    db.SetDone("track/a", {1.5, 1.25, 51200});
    db.SetRunning("track/b");  // and the run is killed here
  }
  StateDb db(dir / "state.sqlite");
  EXPECT_EQ(db.Sync(plan, false), 1);
  EXPECT_EQ(db.Find("track/a")->state, ItemState::kDone);
  EXPECT_DOUBLE_EQ(db.Find("track/a")->cpu_seconds, 1.25);
  EXPECT_EQ(db.Find("track/a")->max_rss_kb, 51200);
  EXPECT_EQ(db.Find("track/b")->state, ItemState::kPending);  // left running: pending again
  db.SetFailed("track/b", "cannot decode", {0.1, 0.1, 1024});
  EXPECT_EQ(db.Sync(plan, false), 1);
  EXPECT_EQ(db.Find("track/b")->state, ItemState::kFailed);  // kept, with its error
  EXPECT_EQ(db.Find("track/b")->error, "cannot decode");
  EXPECT_EQ(db.Find("track/b")->attempts, 1);
  EXPECT_EQ(db.Sync(plan, true), 1);
  EXPECT_EQ(db.Find("track/b")->state, ItemState::kPending);  // --retry-failed
  // A done item whose output is gone, or whose command changed, is done again.
  std::filesystem::remove(plan[0].output);
  EXPECT_EQ(db.Sync(plan, false), 0);
  EXPECT_EQ(db.Find("track/a")->state, ItemState::kPending);
  Write(plan[0].output, "done");
  db.SetDone("track/a", {1.0, 1.0, 1024});
  o.step_args["track"] = {"--detector", "hog"};
  EXPECT_EQ(db.Sync(PlanBatch(m, o), false), 0);
  EXPECT_EQ(db.Find("track/a")->state, ItemState::kPending);
  EXPECT_EQ(db.All().size(), 2u);
}

}  // namespace
}  // namespace avp::batch
