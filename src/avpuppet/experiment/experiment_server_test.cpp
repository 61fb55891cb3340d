// The experiment server over real HTTP on 127.0.0.1: sessions, access control, validation,
// concurrent participants, and a server killed with SIGKILL mid-session.
#include "avpuppet/experiment/experiment_server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/experiment/class_load.h"
#include "avpuppet/experiment/headphone_screen.h"
#include "avpuppet/experiment/placeholder_manifest.h"

namespace avp::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kAdmin = "admin-token-0123456789";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int Status(const httplib::Result& reply) { return reply ? reply->status : -1; }

httplib::Headers Bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

// A participant's side of the protocol, as the page speaks it.
struct Client {
  Client(int port) : http("127.0.0.1", port) {
    http.set_read_timeout(10);
    http.set_connection_timeout(2);
  }
  httplib::Result Register(const json& body = json::object()) {
    auto reply = http.Post("/api/register", body.dump(), "application/json");
    if (reply && reply->status == 201) token = json::parse(reply->body)["token"];
    return reply;
  }
  json State() {
    auto reply = http.Get("/api/state", Bearer(token));
    EXPECT_EQ(Status(reply), 200);
    return reply ? json::parse(reply->body) : json();
  }
  httplib::Result Answer(int seq, const json& response, const json& rt_ms) {
    return http.Post("/api/answer", Bearer(token),
                     json{{"seq", seq}, {"response", response}, {"rt_ms", rt_ms}}.dump(),
                     "application/json");
  }
  httplib::Client http;
  std::string token;
};

ExperimentServerOptions Options(int port = 0) { return {.port = port, .admin_token = kAdmin}; }

class ExperimentServerTest : public ::testing::Test {
 protected:
  void Start(const DesignOptions& design = {}, const ExperimentServerOptions& options = Options()) {
    manifest_ = ReadManifest(WritePlaceholderManifest(dir_ / "stimuli"));
    server_ = std::make_unique<ExperimentServer>(
        manifest_, ExperimentDb::Create(dir_ / "results.sqlite", manifest_, design), options);
    port_ = server_->Bind();
    thread_ = std::thread([this] { server_->Serve(); });
  }
  void TearDown() override {
    if (!server_) return;
    server_->Stop();
    thread_.join();
  }
  // The file of the participant's trial `seq`, from the server's database.
  std::string FileOf(const std::string& participant, int seq) {
    return ReadFile(manifest_.dir / server_->db().Trial(participant, seq).stimulus.file);
  }

  avp::testing::TempDir dir_;
  Manifest manifest_;
  std::unique_ptr<ExperimentServer> server_;
  int port_ = 0;
  std::thread thread_;
};

TEST_F(ExperimentServerTest, RunsASessionToTheEnd) {
  Start();
  Client c(port_);
  ASSERT_EQ(Status(c.http.Get("/")), 200);
  EXPECT_NE(c.http.Get("/")->body.find("/api/answer"), std::string::npos);
  const auto reg = c.Register({{"participant", "anna"}});
  ASSERT_EQ(Status(reg), 201);
  const json r = json::parse(reg->body);
  EXPECT_EQ(r["participant"], "anna");
  EXPECT_EQ(Status(c.Register({{"participant", "anna"}})), 409);

  int answered = 0;
  for (json state = c.State(); !state["done"].get<bool>();) {
    const json t = state["trial"];
    const int seq = t["seq"];
    EXPECT_EQ(seq, answered + 1);
    EXPECT_EQ(t["block"], seq <= 3 ? json("practice") : json(seq <= 11 ? 1 : 2));
    EXPECT_FALSE(t.contains("consonant"));  // the page is not told the answer
    const auto video = c.http.Get(t["stimulus"].get<std::string>(), Bearer(c.token));
    ASSERT_EQ(Status(video), 200);
    EXPECT_EQ(video->body, FileOf("anna", seq));
    EXPECT_EQ(video->get_header_value("Content-Type"), "video/mp4");
    const json choice = t["choices"][seq % 2]["consonant"];
    const auto reply = seq % 4 == 0 ? c.Answer(seq, nullptr, nullptr) : c.Answer(seq, choice, 700);
    ASSERT_EQ(Status(reply), 200) << reply->body;
    const json body = json::parse(reply->body);
    EXPECT_EQ(body["outcome"], "recorded");
    state = body["state"];
    ++answered;
  }
  EXPECT_EQ(answered, 3 + 16);
  const auto csv = c.http.Get("/api/admin/answers.csv", Bearer(kAdmin));
  ASSERT_EQ(Status(csv), 200);
  EXPECT_EQ(std::count(csv->body.begin(), csv->body.end(), '\n'), 1 + answered);
  EXPECT_EQ(csv->body.rfind("participant,group,block,trial,vowel,", 0), 0u);
  const auto status = c.http.Get("/api/admin/status", Bearer(kAdmin));
  ASSERT_EQ(Status(status), 200);
  const json progress = json::parse(status->body)["participants"];
  ASSERT_EQ(progress.size(), 1u);
  EXPECT_EQ(progress[0]["answered"], answered);
}

TEST_F(ExperimentServerTest, ValidatesAnswersAndAcknowledgesRepeats) {
  Start();
  Client c(port_);
  ASSERT_EQ(Status(c.Register()), 201);
  const json t = c.State()["trial"];
  const std::string first = t["choices"][0]["consonant"];
  EXPECT_EQ(Status(c.Answer(2, first, 500)), 409);    // not the next trial
  EXPECT_EQ(Status(c.Answer(999, first, 500)), 404);  // no such trial
  EXPECT_EQ(Status(c.Answer(1, "x", 500)), 400);      // not a choice
  EXPECT_EQ(Status(c.Answer(1, first, 4001)), 400);   // over the time limit
  EXPECT_EQ(Status(c.Answer(1, nullptr, 300)), 400);  // a time-out has no time
  EXPECT_EQ(Status(c.http.Post("/api/answer", Bearer(c.token), "{\"seq\": 1}", "text/plain")), 415);
  EXPECT_EQ(Status(c.http.Post("/api/answer", Bearer(c.token), "{not json", "application/json")),
            400);
  EXPECT_EQ(Status(c.http.Get("/api/stimulus/2", Bearer(c.token))), 409);  // not yet
  EXPECT_EQ(Status(c.http.Get("/api/stimulus/500", Bearer(c.token))), 404);

  const auto reply = c.Answer(1, first, 500);
  ASSERT_EQ(Status(reply), 200);
  EXPECT_EQ(json::parse(reply->body)["outcome"], "recorded");
  const auto again = c.Answer(1, first, 500);
  ASSERT_EQ(Status(again), 200);
  EXPECT_EQ(json::parse(again->body)["outcome"], "duplicate");
  EXPECT_EQ(json::parse(again->body)["state"]["trial"]["seq"], 2);
  EXPECT_EQ(Status(c.http.Get("/api/stimulus/1", Bearer(c.token))), 409);  // played once
  EXPECT_EQ(server_->db().Answers().size(), 1u);
}

TEST_F(ExperimentServerTest, ServesThePageFilesAndTheResearchersTexts) {
  ExperimentServerOptions options = Options();
  options.consent = PageText{PageText::Format::kMarkdown, "# Einverständnis\n"};
  options.instructions = PageText{PageText::Format::kHtml, "<p>Kopfhörer</p>"};
  options.keys = "bd";
  options.words = {{"continue", "Weiter"}, {"tone", "Ton {n}"}};
  Start({.headphone_check = HeadphoneRule::kExclude}, options);
  Client c(port_);
  const std::string page = c.http.Get("/")->body;
  ASSERT_FALSE(PageAssets().empty());
  for (const PageAsset& asset : PageAssets()) {
    const std::string route = "/assets/" + std::string(asset.name);
    EXPECT_NE(page.find(route), std::string::npos) << route << " is not loaded by the page";
    const auto reply = c.http.Get(route);
    ASSERT_EQ(Status(reply), 200) << route;
    EXPECT_EQ(reply->body, asset.content);
    EXPECT_EQ(reply->get_header_value("Content-Type"), asset.content_type);
    EXPECT_EQ(reply->body.find("sourceMappingURL"), std::string::npos) << route;
  }
  EXPECT_NE(c.http.Get("/assets/jspsych.js")->body.find("initJsPsych"), std::string::npos);
  EXPECT_EQ(Status(c.http.Get("/assets/nothing.js")), 404);
  const std::string etag = c.http.Get("/assets/jspsych.js")->get_header_value("ETag");
  EXPECT_EQ(etag.size(), 18u);
  EXPECT_EQ(Status(c.http.Get("/assets/jspsych.js", {{"If-None-Match", etag}})), 304);
  EXPECT_EQ(Status(c.http.Get("/assets/jspsych.js", {{"If-None-Match", "\"0\""}})), 200);

  const auto config = c.http.Get("/api/config");
  ASSERT_EQ(Status(config), 200);
  const json j = json::parse(config->body);
  EXPECT_EQ(j["consent"], (json{{"format", "markdown"}, {"text", "# Einverständnis\n"}}));
  EXPECT_EQ(j["instructions"], (json{{"format", "html"}, {"text", "<p>Kopfhörer</p>"}}));
  EXPECT_EQ(j["keys"], "bd");
  EXPECT_EQ(j["words"]["continue"], "Weiter");
  EXPECT_EQ(j["words"]["tone"], "Ton {n}");
  EXPECT_EQ(j["words"]["title"], "Listening experiment");  // the default where not replaced
  EXPECT_EQ(j["words"].size(), DefaultPageWords().size());
  EXPECT_EQ(j["headphone_check"], "exclude");
  const auto noise = c.http.Get("/api/calibration.wav");
  ASSERT_EQ(Status(noise), 200);
  EXPECT_EQ(noise->get_header_value("Content-Type"), "audio/wav");
  EXPECT_EQ(noise->body, CalibrationNoiseWav());

  EXPECT_EQ(Status(c.Register({{"participant", "p1"}})), 400);  // no consent
  EXPECT_EQ(Status(c.Register({{"participant", "p1"}, {"consent", false}})), 400);
  EXPECT_EQ(Status(c.Register({{"participant", "p1"}, {"consent", true}})), 201);

  ExperimentServerOptions few = Options();
  few.keys = "b";  // two consonants a vowel: two buttons
  EXPECT_THROW(
      ExperimentServer(manifest_, ExperimentDb::Create(dir_ / "k.sqlite", manifest_, {}), few),
      std::runtime_error);
  few.keys = "bb";
  EXPECT_NE(few.Check().find("differ"), std::string::npos);
  few.keys = "bB";
  EXPECT_NE(few.Check().find("differ"), std::string::npos);
  few.keys = "b d";
  EXPECT_NE(few.Check().find("printable"), std::string::npos);
}

TEST(PageWords, ReplacementsAreCheckedAgainstTheDefaults) {
  EXPECT_GT(DefaultPageWords().size(), 20u);
  EXPECT_EQ(MergePageWords({{"agree", "Ich stimme zu"}}).at("agree"), "Ich stimme zu");
  EXPECT_THROW(MergePageWords({{"agre", "x"}}), std::runtime_error);        // no such key
  EXPECT_THROW(MergePageWords({{"tone", "Ton {m}"}}), std::runtime_error);  // no {m}
  avp::testing::TempDir dir;
  const auto write = [&](const std::string& text) {
    std::ofstream(dir / "words.json") << text;
    return dir / "words.json";
  };
  EXPECT_EQ(ReadPageWords(write(R"({"start": "Los"})")).at("start"), "Los");
  for (const std::string bad : {R"({"start": 1})", R"(["start"])", "{", R"({"strat": "Los"})"})
    EXPECT_THROW(ReadPageWords(write(bad)), std::runtime_error) << bad;
}

TEST_F(ExperimentServerTest, RunsTheHeadphoneScreeningBeforeTheTrials) {
  Start({.headphone_check = HeadphoneRule::kExclude});
  const auto screen = [&](Client& c, const std::string& id, bool right) {
    for (int n = 1; n <= 6; ++n) {
      const json state = c.State();
      EXPECT_EQ(state["phase"], "headphones");
      EXPECT_FALSE(state.contains("trial"));
      EXPECT_EQ(state["headphones"]["trial"], n);
      EXPECT_EQ(state["headphones"]["trials"], 6);
      const std::string audio = state["headphones"]["audio"];
      EXPECT_EQ(audio, "/api/headphones/" + std::to_string(n) + ".wav");
      EXPECT_EQ(
          Status(c.http.Get("/api/headphones/" + std::to_string(n + 1) + ".wav", Bearer(c.token))),
          409);
      const auto sound = c.http.Get(audio, Bearer(c.token));
      ASSERT_EQ(Status(sound), 200);
      const HeadphoneTrialPlan plan = server_->db().NextHeadphoneTrial(id)->plan;
      EXPECT_EQ(sound->body, HeadphoneTrialWav(plan));
      EXPECT_EQ(sound->get_header_value("Content-Type"), "audio/wav");
      const auto post = [&](const json& body) {
        return c.http.Post("/api/headphones", Bearer(c.token), body.dump(), "application/json");
      };
      EXPECT_EQ(Status(post({{"trial", n + 1}, {"response", 1}})), n < 6 ? 409 : 404);
      EXPECT_EQ(Status(post({{"trial", n}, {"response", 4}})), 400);
      EXPECT_EQ(Status(post({{"trial", n}})), 400);
      const auto reply = post({{"trial", n}, {"response", right ? plan.quiet : plan.antiphase}});
      ASSERT_EQ(Status(reply), 200) << reply->body;
      EXPECT_EQ(json::parse(reply->body)["outcome"], "recorded");
    }
  };
  Client a(port_), b(port_);
  ASSERT_EQ(Status(a.Register({{"participant", "a"}})), 201);
  EXPECT_EQ(Status(a.http.Get("/api/stimulus/1", Bearer(a.token))), 409);  // not before it
  EXPECT_EQ(Status(a.Answer(1, nullptr, nullptr)), 409);
  EXPECT_EQ(Status(b.http.Get("/api/headphones/1.wav")), 401);
  screen(a, "a", false);
  json state = a.State();
  EXPECT_EQ(state["phase"], "excluded");
  EXPECT_TRUE(state["done"].get<bool>());
  EXPECT_EQ(Status(a.Answer(1, nullptr, nullptr)), 409);
  EXPECT_EQ(Status(a.http.Get("/api/stimulus/1", Bearer(a.token))), 409);

  ASSERT_EQ(Status(b.Register({{"participant", "b"}})), 201);
  screen(b, "b", true);
  state = b.State();
  EXPECT_EQ(state["phase"], "trials");
  EXPECT_EQ(state["trial"]["seq"], 1);
  EXPECT_EQ(Status(b.Answer(1, nullptr, nullptr)), 200);
  const json progress =
      json::parse(b.http.Get("/api/admin/status", Bearer(kAdmin))->body)["participants"];
  EXPECT_EQ(progress[0]["headphones"], "failed");
  EXPECT_EQ(progress[0]["headphones_correct"], 0);
  EXPECT_EQ(progress[1]["headphones"], "passed");
  EXPECT_EQ(progress[1]["headphones_correct"], 6);
}

TEST_F(ExperimentServerTest, ParticipantsReachOnlyTheirOwnTrials) {
  Start();
  Client a(port_), b(port_), nobody(port_);
  ASSERT_EQ(Status(a.Register({{"participant", "a"}})), 201);
  ASSERT_EQ(Status(b.Register({{"participant", "b"}})), 201);
  nobody.token = "0123456789abcdef0123456789abcdef";
  EXPECT_EQ(Status(nobody.http.Get("/api/state")), 401);
  EXPECT_EQ(Status(nobody.http.Get("/api/state", Bearer(nobody.token))), 401);
  EXPECT_EQ(Status(nobody.http.Get("/api/stimulus/1", Bearer(nobody.token))), 401);
  EXPECT_EQ(Status(nobody.Answer(1, "b", 500)), 401);

  // Each token sees its own session and its own stimulus; b's answer moves only b.
  EXPECT_EQ(a.State()["participant"], "a");
  EXPECT_EQ(b.State()["participant"], "b");
  EXPECT_EQ(b.http.Get("/api/stimulus/1", Bearer(b.token))->body, FileOf("b", 1));
  ASSERT_EQ(Status(b.Answer(1, b.State()["trial"]["choices"][0]["consonant"], 400)), 200);
  EXPECT_EQ(a.State()["trial"]["seq"], 1);
  EXPECT_EQ(b.State()["trial"]["seq"], 2);
  EXPECT_EQ(a.http.Get("/api/stimulus/1", Bearer(a.token))->body, FileOf("a", 1));
  EXPECT_EQ(a.http.Get("/api/stimulus/1", Bearer(a.token))->body, FileOf("a", 1));  // a reload
  const std::vector<Progress> progress = server_->db().ListProgress();
  ASSERT_EQ(progress.size(), 2u);
  EXPECT_EQ(progress[0].replayed, 1);  // a: trial 1 sent twice
  EXPECT_EQ(progress[1].replayed, 0);  // b: trial 1 sent once

  // The admin routes: not without the admin token, not with a participant's.
  for (const char* path : {"/api/admin/answers.csv", "/api/admin/status"}) {
    EXPECT_EQ(Status(a.http.Get(path)), 401) << path;
    EXPECT_EQ(Status(a.http.Get(path, Bearer(a.token))), 401) << path;
    EXPECT_EQ(Status(a.http.Get(path, Bearer(std::string(kAdmin) + "x"))), 401) << path;
    EXPECT_EQ(Status(a.http.Get(path, Bearer(kAdmin))), 200) << path;
  }
  EXPECT_EQ(Status(a.http.Post("/api/register", "{}", "text/plain")), 415);
  // A page on another domain pointed at 127.0.0.1 (DNS rebinding) sends its own Host.
  EXPECT_EQ(Status(a.http.Post("/api/register", {{"Host", "evil.example:" + std::to_string(port_)}},
                               "{}", "application/json")),
            403);
  EXPECT_EQ(Status(a.http.Get("/api/state",
                              {{"Host", "evil.example"}, {"Authorization", "Bearer " + a.token}})),
            403);
  EXPECT_EQ(Status(a.http.Get("/", {{"Host", "localhost:" + std::to_string(port_)}})), 200);
  // A body that is not UTF-8: 400 with a JSON error that says so, not an empty 500.
  for (const char* path : {"/api/register", "/api/answer"}) {
    const httplib::Result bad =
        a.http.Post(path, Bearer(a.token), "{\"participant\": \"\xff\xfe\"}", "application/json");
    ASSERT_TRUE(bad) << path;
    EXPECT_EQ(bad->status, 400) << path;
    EXPECT_NE(bad->body.find("\"error\""), std::string::npos) << path << ": " << bad->body;
  }
  // Two Host headers, the loopback one first: refused, whichever a proxy would have read.
  EXPECT_EQ(Status(a.http.Get(
                "/", {{"Host", "localhost:" + std::to_string(port_)}, {"Host", "evil.example"}})),
            400);
  EXPECT_EQ(Status(a.Register({{"participant", "../etc"}})), 400);
}

TEST_F(ExperimentServerTest, ConcurrentParticipantsAreEachRecordedOnce) {
  Start();
  constexpr int kParticipants = 8;
  std::atomic<int> failures{0}, recorded{0}, duplicates{0};
  std::vector<std::thread> threads;
  for (int p = 0; p < kParticipants; ++p)
    threads.emplace_back([&, p] {
      Client c(port_);
      if (Status(c.Register()) != 201) return void(++failures);
      json state = c.State();
      while (!state["done"].get<bool>()) {
        const int seq = state["trial"]["seq"];
        const json choice = state["trial"]["choices"][(seq + p) % 2]["consonant"];
        // Every third answer is sent twice, as a page whose reply was lost would.
        for (int send = 0; send < (seq % 3 == 0 ? 2 : 1); ++send) {
          const auto reply = c.Answer(seq, choice, 100 + seq);
          if (Status(reply) != 200) return void(++failures);
          const json body = json::parse(reply->body);
          ++(body["outcome"] == "recorded" ? recorded : duplicates);
          state = body["state"];
        }
      }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(failures, 0);
  constexpr int kTrials = 3 + 16;
  EXPECT_EQ(recorded, kParticipants * kTrials);
  EXPECT_EQ(duplicates, kParticipants * 6);  // seq 3, 6, ..., 18
  const std::vector<AnswerRow> rows = server_->db().Answers();
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kParticipants * kTrials));
  std::set<std::string> participants;
  std::map<std::string, int> groups;
  for (const AnswerRow& r : rows) participants.insert(r.participant);
  for (const Progress& p : server_->db().ListProgress()) {
    EXPECT_EQ(p.answered, kTrials);
    ++groups[p.group];
  }
  EXPECT_EQ(participants.size(), static_cast<std::size_t>(kParticipants));
  EXPECT_EQ(groups["human"], kParticipants / 2);
  EXPECT_EQ(groups["avatar"], kParticipants / 2);
}

TEST_F(ExperimentServerTest, RegistrationsAreBoundedPerAddressAndPerRun) {
  ExperimentServerOptions options = Options();
  options.max_registrations = 3;
  options.registrations_per_minute = 2;
  Start({}, options);
  Client a(port_), b(port_), c(port_), d(port_);
  EXPECT_EQ(Status(a.Register()), 201);
  EXPECT_EQ(Status(b.Register()), 201);
  const httplib::Result third = c.Register();
  ASSERT_EQ(Status(third), 429);  // a third from 127.0.0.1 within the minute
  EXPECT_NE(json::parse(third->body)["error"].get<std::string>().find("at most 2 a minute"),
            std::string::npos);
  const int retry = std::stoi(third->get_header_value("Retry-After"));
  EXPECT_GE(retry, 1);
  EXPECT_LE(retry, 60);
  EXPECT_EQ(server_->db().ListProgress().size(), 2u);
}

TEST_F(ExperimentServerTest, ARunTakesNoMoreThanItsParticipants) {
  ExperimentServerOptions options = Options();
  options.max_registrations = 3;
  options.registrations_per_minute = 0;
  Start({}, options);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Status(Client(port_).Register()), 201);
  Client late(port_);
  const httplib::Result refused = late.Register();
  ASSERT_EQ(Status(refused), 503);
  EXPECT_NE(refused->body.find("no more participants (3 registered)"), std::string::npos);
  EXPECT_EQ(server_->db().ListProgress().size(), 3u);
  ExperimentServerOptions no_workers = Options(), no_participants = Options();
  no_workers.workers = 0;
  no_participants.max_registrations = 0;
  EXPECT_NE(no_workers.Check(), "");
  EXPECT_NE(no_participants.Check(), "");
}

// A server in a child process, killed with SIGKILL while a participant answers as fast as it
// can, then started again on the same database.
class ServerProcess {
 public:
  ServerProcess(const fs::path& manifest, const fs::path& db, const DesignOptions& design,
                const ExperimentServerOptions& options = Options()) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      try {
        Manifest m = ReadManifest(manifest);
        ExperimentServer server(m, ExperimentDb::Create(db, m, design), options);
        const int port = server.Bind();
        if (::write(fds[1], &port, sizeof(port)) != sizeof(port)) ::_exit(3);
        server.Serve();
      } catch (...) {
        ::_exit(2);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    if (::read(fds[0], &port_, sizeof(port_)) != sizeof(port_)) port_ = -1;
    ::close(fds[0]);
  }
  ~ServerProcess() { Kill(); }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = -1;
};

TEST(ExperimentServerKillTest, NoAcknowledgedAnswerIsLost) {
  avp::testing::TempDir dir;
  const fs::path manifest = WritePlaceholderManifest(dir / "stimuli");
  const fs::path db = dir / "results.sqlite";
  const DesignOptions design{.repetitions = 20};  // 3 + 2 x 80 trials: longer than the kill
  constexpr int kTrials = 3 + 160;

  std::string token, id;
  std::vector<int> acknowledged;
  int in_flight = 0;  // the answer whose reply the kill cut off
  {
    ServerProcess server(manifest, db, design);
    ASSERT_GT(server.port(), 0);
    Client c(server.port());
    ASSERT_EQ(Status(c.Register()), 201);
    token = c.token;
    id = c.State()["participant"];
    std::atomic<int> acks{0};
    std::atomic<bool> stopped{false};
    std::thread answering([&] {
      json state = c.State();
      for (;;) {
        const int seq = state["trial"]["seq"];
        in_flight = seq;
        const auto reply = c.Answer(seq, state["trial"]["choices"][0]["consonant"], 300);
        if (Status(reply) != 200) return void(stopped = true);
        acknowledged.push_back(seq);
        ++acks;
        state = json::parse(reply->body)["state"];
      }
    });
    while (acks < 20 && !stopped) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    server.Kill();
    answering.join();
  }
  ASSERT_GE(acknowledged.size(), 20u);
  ASSERT_LT(acknowledged.size(), static_cast<std::size_t>(kTrials));

  // Every acknowledged answer is in the database; the cut-off one may or may not be.
  {
    ExperimentDb check = ExperimentDb::Open(db);
    const std::vector<AnswerRow> rows = check.Answers();
    ASSERT_GE(rows.size(), acknowledged.size());
    ASSERT_LE(rows.size(), acknowledged.size() + 1);
  }

  ServerProcess restarted(manifest, db, design);
  ASSERT_GT(restarted.port(), 0);
  Client c(restarted.port());
  c.token = token;  // the page kept its token: the session resumes
  json state = c.State();
  EXPECT_EQ(state["participant"], id);
  const int next = state["trial"]["seq"];
  std::printf("killed after %zu acknowledged answers; the cut-off answer was %s\n",
              acknowledged.size(), next == in_flight ? "not committed" : "committed");
  EXPECT_TRUE(next == in_flight || next == in_flight + 1) << next << " after " << in_flight;
  // The page re-sends the answer it had no reply for: recorded or duplicate, never twice.
  const auto resend = c.Answer(in_flight, state["trial"]["choices"][0]["consonant"], 300);
  ASSERT_EQ(Status(resend), 200);
  EXPECT_EQ(json::parse(resend->body)["outcome"], next == in_flight ? "recorded" : "duplicate");
  for (state = json::parse(resend->body)["state"]; !state["done"].get<bool>();) {
    const auto reply = c.Answer(state["trial"]["seq"], nullptr, nullptr);
    ASSERT_EQ(Status(reply), 200);
    state = json::parse(reply->body)["state"];
  }
  restarted.Kill();
  ExperimentDb check = ExperimentDb::Open(db);
  const std::vector<AnswerRow> rows = check.Answers();
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kTrials));
  for (std::size_t i = 0; i < acknowledged.size(); ++i)
    EXPECT_TRUE(rows[i].response.has_value()) << "acknowledged answer " << i + 1 << " lost";
}

// A class at once: 200 participants, each on its own kept-alive connection (as browsers keep
// them), registering together and answering as fast as the server replies; the server killed
// with SIGKILL part-way, started again on the same database, and every session resumed with its
// token. Nothing fails while the server runs, no acknowledged answer is lost, none is recorded
// twice. (The latency of this load is `avpuppet bench experiment`'s.)
TEST(ExperimentServerKillTest, AClassOfTwoHundredOnKeptAliveConnectionsLosesNothing) {
  avp::testing::TempDir dir;
  const fs::path manifest = WritePlaceholderManifest(dir / "stimuli");
  const fs::path db = dir / "results.sqlite";
  const DesignOptions design{.repetitions = 1};
  constexpr int kTrials = 3 + 2 * 4, kParticipants = 200;  // 2 blocks of 4 stimuli, once each
  ExperimentServerOptions options = Options();
  options.registrations_per_minute = 0;  // one address registers the whole class

  ClassLoad first;
  {
    ServerProcess server(manifest, db, design, options);
    ASSERT_GT(server.port(), 0);
    std::atomic<bool> stop{false};
    std::atomic<long long> acks{0};
    std::thread load([&] {
      first = RunClass({.port = server.port(), .participants = kParticipants}, &stop, &acks);
    });
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
    while (acks < kParticipants * kTrials / 3 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop = true;
    server.Kill();
    load.join();
  }
  std::size_t acknowledged = 0;
  std::map<std::string, std::size_t> acked_by;
  for (const ClassParticipant& p : first.participants) {
    EXPECT_EQ(p.error, "") << "while the server ran";
    ASSERT_FALSE(p.token.empty()) << "every participant registered";
    acknowledged += p.acknowledged.size();
    acked_by[p.id] = p.acknowledged.size();
  }
  ASSERT_GE(acknowledged, std::size_t(kParticipants * kTrials / 3));
  ASSERT_LT(acknowledged, std::size_t(kParticipants * kTrials)) << "the kill came too late";
  {
    // Each participant's acknowledged answers are there (answers are in order), and at most
    // the one whose reply the kill cut off besides.
    ExperimentDb check = ExperimentDb::Open(db);
    std::map<std::string, std::size_t> rows_by;
    for (const AnswerRow& r : check.Answers()) ++rows_by[r.participant];
    for (const auto& [id, acked] : acked_by) {
      EXPECT_GE(rows_by[id], acked) << id << ": an acknowledged answer was lost";
      EXPECT_LE(rows_by[id], acked + 1) << id;
    }
  }

  ServerProcess restarted(manifest, db, design, options);
  ASSERT_GT(restarted.port(), 0);
  const ClassLoad second = ResumeClass({.port = restarted.port()}, first.participants);
  restarted.Kill();
  for (const ClassParticipant& p : second.participants) {
    EXPECT_EQ(p.error, "");
    EXPECT_TRUE(p.done) << p.id;
  }
  ExperimentDb check = ExperimentDb::Open(db);
  std::map<std::string, std::set<std::pair<int, int>>> trials_by;
  std::size_t rows = 0;
  for (const AnswerRow& r : check.Answers()) {
    ++rows;
    EXPECT_TRUE(trials_by[r.participant].insert({r.block, r.trial}).second)
        << r.participant << " answered block " << r.block << " trial " << r.trial << " twice";
    EXPECT_TRUE(r.response.has_value());
  }
  EXPECT_EQ(rows, std::size_t(kParticipants * kTrials));
  EXPECT_EQ(trials_by.size(), std::size_t(kParticipants));
  std::printf("killed after %zu of %d answers; %.0f requests/s before the kill\n", acknowledged,
              kParticipants * kTrials, double(first.latencies_ms.size()) / first.seconds);
}

}  // namespace
}  // namespace avp::experiment
