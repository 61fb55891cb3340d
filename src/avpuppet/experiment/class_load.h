// A class at once, as a running experiment server sees it: each participant a thread with its
// own kept-alive HTTP connection (as a browser keeps one), registering and then doing every
// trial as the page does (the stimulus, a pause to watch and choose, the answer), with every
// request's latency recorded. The server's load test, its kill test and
// `avpuppet bench experiment` share it.
//
// Thread safety: RunClass starts and joins its own threads; `stop` may be set from any thread.
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace avp::experiment {

// One participant's session as the client saw it.
struct ClassParticipant {
  std::string id, token;          // from /api/register
  std::vector<int> acknowledged;  // trials whose answer the server acknowledged (200), in order
  int in_flight = -1;             // the trial whose answer was sent last (-1: none yet)
  std::string in_flight_answer;   // that answer's JSON body
  bool done = false;              // the server said the session is complete
  std::string error;              // the first failure: status and body, or "no reply"; "" if none
};

struct ClassLoadOptions {
  std::string host = "127.0.0.1";
  int port = 0;
  int participants = 200;
  // Each participant's pause between receiving the stimulus and answering (watching it and
  // choosing), drawn per trial uniformly from [think_ms / 2, 3 think_ms / 2] (people differ,
  // trial by trial), from a seed per participant; 0: answer at once.
  int think_ms = 0;
  // 0: every participant registers at once, and all start when all have registered (the
  // hardest start). Else each registers at a moment drawn uniformly from the first `arrival_ms`
  // (a class opening the page when told to) and starts at once.
  int arrival_ms = 0;
};

struct ClassLoad {
  std::vector<ClassParticipant> participants;
  // Every session request's (the state, stimuli and answers), from sending to the whole reply.
  std::vector<double> latencies_ms;
  std::vector<double> registration_ms;  // the registrations', all at the start
  double seconds = 0.0;                 // wall time of the run
  long long answers = 0;                // answers acknowledged in this run
};

// Registers `options.participants` participants (all before any starts, or spread over
// options.arrival_ms) and runs their sessions to the end. A participant stops at its first failure
// (recorded in its `error`), or when `stop` becomes true (then its failures are not recorded: a
// server killed on purpose). `acknowledged`, if given, counts the answers acknowledged so far.
ClassLoad RunClass(const ClassLoadOptions& options, const std::atomic<bool>* stop = nullptr,
                   std::atomic<long long>* acknowledged = nullptr);

// Resumes each session (its token; the answer left in flight is sent again, as a page whose
// reply was lost re-sends it) and runs it to the end.
ClassLoad ResumeClass(const ClassLoadOptions& options, std::vector<ClassParticipant> sessions);

}  // namespace avp::experiment
