// The whole driving stack (bringup/four_way_h_random.yaml: SUMO, route, predictor, imagination,
// H-RANDOM, controller, metrics) runs three episodes while a Cyclone DDS participant, another
// vendor, floods every plain topic the stack reads with malformed samples: NaN and infinite
// numbers, counts over capacity, negative dimensions, unknown reasons, with stamps of old, current
// and absurd steps. Every one is dropped at the subscription (driving::check), the graph keeps
// running, and its episodes are the same, step for step and return for return, as without the
// peer. Asserted on the metrics' results, and on the peer's writers having matched the stack's
// readers (else the attack never reached it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cyclone_peer.hpp"
#include "iahrl/testing/isolation.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/reference_path.hpp"
#include "iahrl_msgs/msg/step_result.hpp"

namespace iahrl {
namespace {

namespace fs = std::filesystem;
namespace msg = iahrl_msgs::msg;
using namespace std::chrono_literals;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The per-episode records of one run of the graph (its results file from "per_episode" on).
std::string run_graph(const fs::path& out) {
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string cmd = std::string("timeout 120 ") + IAHRL_BIN + " launch " + IAHRL_SOURCE +
                          "/bringup/four_way_h_random.yaml --set metrics.episodes=3" +
                          " --set metrics.output_dir=" + out.string() + " > " +
                          (out / "launch.log").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << "the launch failed; see " << (out / "launch.log");
  std::ifstream f(out / "four_way_h_random.json");
  std::stringstream s;
  s << f.rdbuf();
  const std::string text = s.str();
  const auto at = text.find("\"per_episode\"");
  EXPECT_NE(at, std::string::npos) << "no results in " << out;
  return at == std::string::npos ? "" : text.substr(at);
}

// One malformed sample of each kind per topic, the stamp set by the caller.
struct Attack {
  testing::CyclonePeer peer{testing::test_domain()};
  struct Writer {
    int32_t handle;
    std::string topic;
    uint32_t matched = 0;
  };
  std::vector<Writer> writers;

  template <class T>
  int32_t writer(const char* ros_type, const char* dds_type, const char* topic, bool latched) {
    EXPECT_EQ(peer.c_size(ros_type), sizeof(T)) << ros_type << ": the C and C++ layouts differ";
    writers.push_back({peer.create_writer(ros_type, dds_type, topic,
                                          testing::CycloneReliability::kReliable, latched),
                       topic});
    return writers.back().handle;
  }

  int32_t ego = writer<msg::EgoState>("iahrl_msgs/msg/EgoState", "iahrl_msgs::msg::dds_::EgoState_",
                                      "rt/sim/ego", false);
  int32_t objects = writer<msg::ObjectArray>(
      "iahrl_msgs/msg/ObjectArray", "iahrl_msgs::msg::dds_::ObjectArray_", "rt/sim/objects", false);
  int32_t step = writer<msg::StepResult>(
      "iahrl_msgs/msg/StepResult", "iahrl_msgs::msg::dds_::StepResult_", "rt/sim/step", false);
  int32_t command = writer<msg::ControlCommand>("iahrl_msgs/msg/ControlCommand",
                                                "iahrl_msgs::msg::dds_::ControlCommand_",
                                                "rt/control/command", false);
  int32_t predictions = writer<msg::PredictedObjects>("iahrl_msgs/msg/PredictedObjects",
                                                      "iahrl_msgs::msg::dds_::PredictedObjects_",
                                                      "rt/perception/predictions", false);
  int32_t behaviors =
      writer<msg::Behaviors>("iahrl_msgs/msg/Behaviors", "iahrl_msgs::msg::dds_::Behaviors_",
                             "rt/imagination/behaviors", false);
  int32_t decision = writer<msg::Decision>(
      "iahrl_msgs/msg/Decision", "iahrl_msgs::msg::dds_::Decision_", "rt/decision/behavior", false);
  int32_t reference = writer<msg::ReferencePath>("iahrl_msgs/msg/ReferencePath",
                                                 "iahrl_msgs::msg::dds_::ReferencePath_",
                                                 "rt/route/reference", true);
  int32_t target = writer<msg::ReferencePath>("iahrl_msgs/msg/ReferencePath",
                                              "iahrl_msgs::msg::dds_::ReferencePath_",
                                              "rt/route/target_lane", true);

  template <class T>
  void send(int32_t w, T sample, uint64_t episode, uint64_t k) {
    sample.stamp().episode(episode);
    sample.stamp().step(k);
    peer.write(w, &sample);
  }

  void round(uint64_t episode, uint64_t k) {
    msg::EgoState e{};
    e.length_m(4.5);
    e.width_m(1.8);
    e.speed_mps(kNan);
    send(ego, e, episode, k);
    e.speed_mps(3);
    e.x_m(kInf);
    send(ego, e, episode, k);
    e.x_m(0);
    e.width_m(-2);
    send(ego, e, episode, k);

    static msg::ObjectArray o{};
    o.count(msg::ObjectArray_Constants::CAPACITY + 1);
    send(objects, o, episode, k);
    o.count(1);
    o.objects()[0].y_m(kNan);
    send(objects, o, episode, k);

    msg::StepResult r{};
    r.reward(kNan);
    send(step, r, episode, k);
    r.reward(0);
    r.reason(77);
    send(step, r, episode, k);

    msg::ControlCommand c{};
    c.throttle(kNan);
    send(command, c, episode, k);

    static msg::PredictedObjects p{};
    p.count(msg::PredictedObjects_Constants::CAPACITY + 1);
    send(predictions, p, episode, k);
    p.count(1);
    p.objects()[0].point_count(msg::PredictedTrajectory_Constants::MAX_POINTS + 1);
    send(predictions, p, episode, k);

    static msg::Behaviors b{};
    b.count(msg::Behaviors_Constants::CAPACITY + 1);
    send(behaviors, b, episode, k);
    b.count(2);
    b.items()[1].point_count(1);
    b.items()[1].x_m()[0] = kNan;
    send(behaviors, b, episode, k);

    static msg::Decision d{};
    d.behavior().point_count(msg::Behavior_Constants::MAX_TRAJECTORY_POINTS + 1);
    send(decision, d, episode, k);

    static msg::ReferencePath ref{};
    ref.point_count(msg::ReferencePath_Constants::CAPACITY + 1);
    send(reference, ref, episode, k);
    ref.point_count(2);
    ref.x_m()[1] = kInf;
    send(target, ref, episode, k);
  }
};

TEST(MalformedPeer, TheDrivingStackDropsEverySampleAndItsEpisodesDoNotChange) {
  const fs::path dir = fs::temp_directory_path() / ("iahrl_malformed_" + std::to_string(getpid()));
  const std::string clean = run_graph(dir / "clean");
  ASSERT_FALSE(clean.empty());

  Attack attack;
  std::atomic<bool> running{true};
  std::atomic<uint64_t> rounds{0};
  std::mutex matched_mutex;  // guards Attack::Writer::matched
  std::thread flood([&] {
    // Stamps: the start, steps the stack is likely at, and absurd ones.
    const std::array<std::pair<uint64_t, uint64_t>, 5> stamps{
        {{0, 0}, {0, 100}, {1, 400}, {2, 900}, {1ull << 40, 1ull << 50}}};
    while (running) {
      const auto& [episode, k] = stamps[rounds % stamps.size()];
      attack.round(episode, k + rounds / stamps.size());
      {
        std::lock_guard<std::mutex> lock(matched_mutex);
        for (auto& w : attack.writers)
          w.matched = std::max(w.matched, attack.peer.matched_readers(w.handle));
      }
      ++rounds;
      // ~50 rounds a second. A flood is another attack: every reader keeps the last 10 samples
      // of a topic from all writers together (KEEP_LAST, no key), so a peer that writes faster
      // than a stalled stack takes can push a sample of the stack's own out before it is read,
      // and the lockstep waits for it forever. Seen once in 10 runs at this rate with a
      // training run loading the machine; the answer is access control (DDS Security), not
      // validation.
      std::this_thread::sleep_for(20ms);
    }
  });
  // A run of three episodes takes about a second: on a loaded machine it can be over before the
  // peer and the stack have discovered each other, and then nothing was attacked. Such a run is
  // done again (up to three times): the last must have met the peer on every topic, and every
  // one must equal the clean run.
  std::string attacked, log;
  std::vector<std::string> unmatched;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    // The last run's readers gone (the peer has seen them leave), the counts start again.
    uint32_t left = 0;
    for (int i = 0; i < 100; ++i) {
      left = 0;
      for (const auto& w : attack.writers) left += attack.peer.matched_readers(w.handle);
      if (left == 0) break;
      std::this_thread::sleep_for(50ms);
    }
    if (left != 0) {  // (no ASSERT: the flood thread must be joined below)
      ADD_FAILURE() << "the last run's readers were still matched 5 s after it ended";
      break;
    }
    {
      std::lock_guard<std::mutex> lock(matched_mutex);
      for (auto& w : attack.writers) w.matched = 0;
    }
    const fs::path out = dir / ("attacked_" + std::to_string(attempt));
    attacked = run_graph(out);
    EXPECT_EQ(attacked, clean) << "the episodes changed under the malformed peer (run " << attempt
                               << ", " << out << ")";
    std::ifstream f(out / "launch.log");
    std::stringstream text;
    text << f.rdbuf();
    log = text.str();
    unmatched.clear();
    {
      std::lock_guard<std::mutex> lock(matched_mutex);
      for (const auto& w : attack.writers)
        if (w.matched == 0) unmatched.push_back(w.topic);
    }
    const bool reported = log.find("rejected") != std::string::npos;
    if ((unmatched.empty() && reported) || HasFailure()) break;
    std::cout << "run " << attempt << " ended with " << unmatched.size()
              << " topics not yet matched by the peer" << (reported ? "" : ", nothing rejected")
              << "; again\n";
  }
  running = false;
  flood.join();

  for (const auto& topic : unmatched)
    ADD_FAILURE() << topic << ": no reader of the stack matched the peer";
  EXPECT_GT(rounds.load(), 20u) << "the peer hardly sent anything";
  // The stack said what it dropped (the log is only a cross-check: the data above is the test).
  EXPECT_NE(log.find("rejected"), std::string::npos);
  std::cout << rounds.load() << " rounds of " << attack.writers.size()
            << " topics; what the stack reported:\n";
  std::stringstream lines(log);
  for (std::string line; std::getline(lines, line);)
    if (line.find("rejected") != std::string::npos) std::cout << "  " << line << "\n";
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace iahrl
