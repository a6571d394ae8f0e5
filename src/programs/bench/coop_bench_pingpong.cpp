// coop_bench_pingpong: the raw Fast DDS baseline of the bench. A ping participant writes an
// AgentStateMsg (the size of the project's state sample) at a fixed rate, a pong participant
// echoes it on a second topic from Fast DDS's delivering thread; the ping side times the round
// trip where the reply is delivered. Same profile file and set as
// the project's run, so the comparison is transport for transport.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/keyedPubSubTypes.h"

namespace {

namespace dds = coop::dds;
namespace msg = coop::msg;

bool waitUntil(const std::function<bool()>& ready, double timeout_s, double poll_s = 0.002) {
  const double until = dds::monotonicSeconds() + timeout_s;
  while (!ready()) {
    if (dds::monotonicSeconds() > until) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  return true;
}

/// Echoes every ping from the delivering thread (Fast DDS's fastest path: no wake-up of a
/// thread of ours), as the project's agents and simulator answer.
template <typename PubSub>
void pong(dds::Participant& p, const std::string& prefix, int samples) {
  using Msg = typename PubSub::type;
  auto in = p.reader<PubSub>(prefix + "/ping");
  auto out = p.writer<PubSub>(prefix + "/pong");
  std::atomic<int> echoed{0};
  Msg m;
  in.onData([&] {
    while (in.take(m) == dds::TakeStatus::kTaken) {
      out.write(m);
      echoed.fetch_add(1);
    }
  });
  if (!waitUntil([&] { return in.matched() >= 1 && out.matched() >= 1; }, 20)) {
    throw std::runtime_error("pong: no ping participant");
  }
  if (!waitUntil([&] { return echoed.load() >= samples; }, 5.0 + samples / 100.0)) {
    throw std::runtime_error("pong: ping went silent after " + std::to_string(echoed.load()));
  }
  in.onData(nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the last reply leave
}

/// Writes a ping per period and times the reply where it is delivered (round trip / 2).
template <typename PubSub>
nlohmann::json ping(dds::Participant& p, const std::string& prefix, int samples, double rate_hz) {
  using Msg = typename PubSub::type;
  auto out = p.writer<PubSub>(prefix + "/ping");
  auto in = p.reader<PubSub>(prefix + "/pong");
  std::atomic<int> replies{0};
  std::atomic<double> replied_at{0.0};
  Msg r;
  in.onData([&] {
    while (in.take(r) == dds::TakeStatus::kTaken) {
      replied_at.store(dds::monotonicSeconds());
      replies.fetch_add(1);
    }
  });
  if (!waitUntil([&] { return in.matched() >= 1 && out.matched() >= 1; }, 20)) {
    throw std::runtime_error("ping: no pong participant");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  dds::SampleStats one_way(static_cast<std::size_t>(samples));
  dds::PeriodicTimer timer(1.0 / rate_hz, dds::monotonicIn(0.01));
  Msg m;
  for (int k = 0; k < samples; ++k) {
    timer.waitNext();
    const double sent = dds::monotonicSeconds();
    out.write(m);
    // Waiting here is off the timed path: the reply's time is taken where it is delivered.
    if (!waitUntil([&] { return replies.load() > k; }, 5.0, 0.0002)) {
      throw std::runtime_error("ping: no reply to sample " + std::to_string(k));
    }
    one_way.add(1e6 * (replied_at.load() - sent) / 2.0);
  }
  in.onData(nullptr);
  return {{"one_way_us", one_way.summary()}, {"samples", samples}, {"rate_hz", rate_hz}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "coop_bench_pingpong: raw Fast DDS ping-pong of an AgentStateMsg, the baseline of "
      "the project's latency; prints the one-way latency (round trip / 2) as JSON."};
  std::string role = "both";
  std::string profiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";
  std::string profile = "reliable";
  std::string prefix = "coop_bench";
  int domain = 0;
  int samples = 3000;
  double rate_hz = 1000.0;
  app.add_option("--role", role,
                 "ping, pong (separate processes) or both (two participants, one process)")
      ->check(CLI::IsMember({"ping", "pong", "both"}));
  app.add_option("--profiles", profiles, "Fast DDS profile file");
  app.add_option("--profile", profile, "Profile set");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--topic-prefix", prefix, "Topic name prefix");
  app.add_option("--samples", samples, "Round trips")->check(CLI::PositiveNumber);
  app.add_option("--rate", rate_hz, "Round trips per second")->check(CLI::PositiveNumber);
  bool keyed = false;
  app.add_flag("--keyed", keyed,
               "Use the keyed KeyedAgentStateMsg (agent id as key), which cannot use data sharing");
  CLI11_PARSE(app, argc, argv);
  try {
    coop::dds::loadProfileSet({profiles, profile});
    auto measure = [&](auto type_tag) {
      using PubSub = decltype(type_tag);
      if (role == "pong") {
        coop::dds::Participant p(domain, {profiles, profile});
        pong<PubSub>(p, prefix, samples);
        return;
      }
      coop::dds::Participant a(domain, {profiles, profile});
      if (role == "ping") {
        nlohmann::json result = ping<PubSub>(a, prefix, samples, rate_hz);
        result["keyed"] = keyed;
        std::printf("%s\n", result.dump().c_str());
        return;
      }
      coop::dds::Participant b(domain, {profiles, profile});
      std::thread echo([&] { pong<PubSub>(b, prefix, samples); });
      nlohmann::json result = ping<PubSub>(a, prefix, samples, rate_hz);
      echo.join();
      result["keyed"] = keyed;
      std::printf("%s\n", result.dump().c_str());
    };
    if (keyed) {
      measure(coop::msg::KeyedAgentStateMsgPubSubType{});
    } else {
      measure(coop::msg::AgentStateMsgPubSubType{});
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coop_bench_pingpong: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
