// DDS Security of the secure profile sets: each test makes its own files with
// scripts/make_security.sh (its own topic prefix and domain), lets a legitimate pair of
// participants prove the path works, and shows that what an intruder sends or asks for is
// refused: no match, no sample. Intraprocess delivery is off, so every sample crosses the
// transport (and the security plugins) even inside this one process.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/filter.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/security.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

namespace fs = std::filesystem;
using Command = msg::JointTorqueCommandMsgPubSubType;
using State = msg::AgentStateMsgPubSubType;

const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";
// How long an intruder gets to be heard. Discovery and the authentication handshake of the
// legitimate pair finish well inside it on this machine; the intruder starts before them.
constexpr double kIntruderWindow_s = 3.0;
constexpr double kMatchTimeout_s = 30.0;

int run(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1").c_str());
}

// A torque value per test: tests running side by side must not find each other's bytes.
double torqueOfThisTest() {
  const std::size_t h = std::hash<std::string>{}(test::testName());
  return 1.0 + static_cast<double>(h % 1000003) / 7919.0 + 1.0 / 3.0;
}

msg::JointTorqueCommandMsg commandWith(double torque_Nm, std::uint64_t sequence) {
  msg::JointTorqueCommandMsg m;
  m.joint_count(3);
  m.torque()[0] = torque_Nm;
  m.for_sequence(sequence);
  return m;
}

class Security : public ::testing::Test {
 protected:
  void SetUp() override {
    // Every sample goes through the transport: nothing bypasses the crypto plugin.
    setIntraprocessDelivery(Transport::kUdpLoopback);
    std::string name = test::testName();
    std::replace_if(
        name.begin(), name.end(), [](char c) { return !std::isalnum(c); }, '_');
    prefix_ = "sec_" + name;
    dir_ = fs::path(COOP_TEST_TMP_DIR) / ("security_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    ASSERT_EQ(makeSecurity(dir_), 0) << "scripts/make_security.sh failed for " << dir_;
    ASSERT_NO_THROW(loadProfileSet({kProfiles, "secure"}));
  }
  void TearDown() override { fs::remove_all(dir_); }

  int makeSecurity(const fs::path& out) const {
    return run(std::string(COOP_SOURCE_DIR) + "/scripts/make_security.sh --agents 2 --days 2" +
               " --topic-prefix " + prefix_ + " --out '" + out.string() + "'");
  }
  ProfileSelection identity(const std::string& set, const std::string& name,
                            const fs::path& dir = {}) const {
    ProfileSelection s{kProfiles, set};
    s.security_dir = (dir.empty() ? dir_ : dir).string();
    s.identity = name;
    return s;
  }
  std::string topic(const std::string& kind) const { return prefix_ + "/agent_1/" + kind; }

  /// The legitimate pair: agent 1's command reaches the simulator (the path works).
  void expectCommandDelivered(Writer<Command>& agent, Reader<Command>& simulator, double torque) {
    ASSERT_TRUE(test::waitUntil([&] { return agent.matched() == 1; }, kMatchTimeout_s))
        << "agent_1 never matched the simulator: the secure path itself is broken";
    msg::JointTorqueCommandMsg sent = commandWith(torque, 1);
    ASSERT_TRUE(agent.write(sent));
    ASSERT_TRUE(simulator.waitForData(10.0));
    msg::JointTorqueCommandMsg got;
    ASSERT_EQ(simulator.take(got), TakeStatus::kTaken);
    EXPECT_EQ(got.torque()[0], torque);
  }

  /// Writes `torque` from the intruder for the window; true if the simulator took any of it.
  static bool intruderHeard(Writer<Command>& intruder, Reader<Command>& simulator, double torque) {
    bool heard = false;
    msg::JointTorqueCommandMsg m = commandWith(torque, 2);
    test::waitUntil(
        [&] {
          intruder.write(m);
          msg::JointTorqueCommandMsg got;
          while (simulator.take(got) == TakeStatus::kTaken) {
            heard = heard || got.torque()[0] == torque;
          }
          return false;
        },
        kIntruderWindow_s);
    return heard;
  }

  std::string prefix_;
  fs::path dir_;
};

TEST_F(Security, SecureSetWithoutItsFilesIsRefusedByName) {
  ProfileSelection s{kProfiles, "secure"};
  s.identity = "agent_1";
  try {
    Participant p(test::testDomain(), s);
    FAIL() << "a secure participant was made without its security files";
  } catch (const ProfileError& e) {
    EXPECT_NE(std::string(e.what()).find("--security-dir"), std::string::npos) << e.what();
  }
  s.security_dir = dir_.string();
  s.identity = "agent_7";  // make_security.sh made agent_1 and agent_2 only
  try {
    Participant p(test::testDomain(), s);
    FAIL() << "a participant was made for an identity without files";
  } catch (const ProfileError& e) {
    EXPECT_NE(std::string(e.what()).find("agent_7/cert.pem: missing"), std::string::npos)
        << e.what();
  }
}

// A participant of the `reliable` set (no identity) on the same domain and topics: it matches
// nobody, hears no state, and its commands never reach the simulator.
TEST_F(Security, ParticipantWithoutIdentityHearsNothingAndMovesNothing) {
  const int domain = test::testDomain();
  Participant simulator(domain, identity("secure", "simulator"));
  Participant agent(domain, identity("secure", "agent_1"));
  loadProfileSet({kProfiles, "reliable"});
  Participant intruder(domain, {kProfiles, "reliable"});
  Reader<Command> commands = simulator.reader<Command>(topic("command"));
  Writer<State> states = simulator.writer<State>(topic("state"));
  Writer<Command> intruder_commands = intruder.writer<Command>(topic("command"));
  Reader<State> intruder_states = intruder.reader<State>(topic("state"));
  Writer<Command> agent_commands = agent.writer<Command>(topic("command"));
  Reader<State> agent_states = agent.reader<State>(topic("state"));

  expectCommandDelivered(agent_commands, commands, 1.5);
  ASSERT_TRUE(test::waitUntil([&] { return states.matched() == 1; }, kMatchTimeout_s));
  msg::AgentStateMsg state;
  state.header().sequence(7);
  ASSERT_TRUE(states.write(state));
  ASSERT_TRUE(agent_states.waitForData(10.0)) << "agent_1 did not get the state (control)";

  EXPECT_FALSE(intruderHeard(intruder_commands, commands, torqueOfThisTest()))
      << "the simulator took a command from a participant without identity";
  EXPECT_EQ(intruder_commands.matched(), 0);
  EXPECT_EQ(intruder_states.matched(), 0);
  states.write(state);
  EXPECT_FALSE(intruder_states.waitForData(0.5)) << "a participant without identity read a state";
  EXPECT_EQ(commands.matched(), 1) << "the simulator's command reader matched more than agent_1";
}

// agent_2 is authenticated but its permissions name only agent_2's topics: Fast DDS refuses
// its writer on agent_1's command topic, while its own command topic works.
TEST_F(Security, ValidIdentityWithoutPermissionCannotWriteAnotherArmsCommand) {
  const int domain = test::testDomain();
  Participant simulator(domain, identity("secure", "simulator"));
  Participant agent2(domain, identity("secure", "agent_2"));
  Reader<Command> commands1 = simulator.reader<Command>(topic("command"));
  Reader<Command> commands2 = simulator.reader<Command>(prefix_ + "/agent_2/command");
  try {
    agent2.writer<Command>(topic("command"));
    FAIL() << "agent_2 got a writer on " << topic("command");
  } catch (const ProfileError& e) {
    EXPECT_NE(std::string(e.what()).find("security identity 'agent_2'"), std::string::npos)
        << e.what();
  }
  try {
    agent2.reader<State>(topic("state"));
    FAIL() << "agent_2 got a reader on " << topic("state");
  } catch (const ProfileError&) {
  }
  Writer<Command> own = agent2.writer<Command>(prefix_ + "/agent_2/command");
  expectCommandDelivered(own, commands2, 2.5);  // the identity itself is fine
  EXPECT_EQ(commands1.matched(), 0) << "someone matched agent_1's command reader";
  msg::JointTorqueCommandMsg got;
  EXPECT_EQ(commands1.take(got), TakeStatus::kNoSample);
}

// Each role's permissions refuse it the writers of another role's topics: the recorder writes
// no command and no state, the simulator no command, an agent no state. Each participant also
// gets what its role allows, so a refusal is the permissions', not a broken participant.
TEST_F(Security, EachRoleIsRefusedTheWritersOfTheOthers) {
  const int domain = test::testDomain();
  const auto refused = [&](Participant& p, const std::string& who, const std::string& kind) {
    try {
      if (kind == "command") {
        p.writer<Command>(topic(kind));
      } else {
        p.writer<State>(topic(kind));
      }
      ADD_FAILURE() << who << " got a writer on " << topic(kind);
    } catch (const ProfileError& e) {
      EXPECT_NE(std::string(e.what()).find("security identity '" + who + "'"), std::string::npos)
          << e.what();
    }
  };
  Participant recorder(domain, identity("secure", "recorder"));
  refused(recorder, "recorder", "command");
  refused(recorder, "recorder", "state");
  EXPECT_NO_THROW(recorder.reader<State>(topic("state")));
  Participant simulator(domain, identity("secure", "simulator"));
  refused(simulator, "simulator", "command");
  EXPECT_NO_THROW(simulator.writer<State>(topic("state")));
  Participant agent1(domain, identity("secure", "agent_1"));
  refused(agent1, "agent_1", "state");
  EXPECT_NO_THROW(agent1.writer<Command>(topic("command")));
}

// An intruder with its own CAs: a certificate for "agent_1" and agent_1's permissions, all
// signed by a CA the run does not trust. It creates its participant (its own CAs vouch for it)
// but the simulator's authentication refuses it: no match, no command taken.
TEST_F(Security, ForeignCertificateIsRefused) {
  const fs::path foreign = dir_.string() + "_foreign";
  ASSERT_EQ(makeSecurity(foreign), 0);
  const int domain = test::testDomain();
  Participant simulator(domain, identity("secure", "simulator"));
  Participant intruder(domain, identity("secure", "agent_1", foreign));
  Participant agent(domain, identity("secure", "agent_1"));
  Reader<Command> commands = simulator.reader<Command>(topic("command"));
  Writer<Command> intruder_commands = intruder.writer<Command>(topic("command"));
  Writer<Command> agent_commands = agent.writer<Command>(topic("command"));

  expectCommandDelivered(agent_commands, commands, 3.5);
  EXPECT_FALSE(intruderHeard(intruder_commands, commands, torqueOfThisTest()))
      << "the simulator took a command signed by a foreign CA";
  EXPECT_EQ(intruder_commands.matched(), 0);
  EXPECT_EQ(commands.matched(), 1);
  fs::remove_all(foreign);
}

// agent_1's certificate from the right CA, expired: PKI-DH refuses it when the participant is
// made (Fast DDS verifies its own identity against the CA, dates included), so it never joins.
TEST_F(Security, ExpiredCertificateIsRefused) {
  const fs::path expired = dir_.string() + "_expired";
  ASSERT_EQ(run(std::string(COOP_SOURCE_DIR) + "/tests/middleware/make_expired_identity.sh '" +
                dir_.string() + "' agent_1 '" + expired.string() + "'"),
            0);
  ASSERT_NE(run("openssl verify -CAfile '" + dir_.string() + "/identity_ca.pem' '" +
                expired.string() + "/agent_1/cert.pem'"),
            0)
      << "the test's certificate is not expired";
  const int domain = test::testDomain();
  Participant simulator(domain, identity("secure", "simulator"));
  Reader<Command> commands = simulator.reader<Command>(topic("command"));
  EXPECT_THROW(Participant(domain, identity("secure", "agent_1", expired)), ProfileError);
  // The same name with its valid certificate is accepted: only the date differs.
  Participant agent(domain, identity("secure", "agent_1"));
  Writer<Command> agent_commands = agent.writer<Command>(topic("command"));
  expectCommandDelivered(agent_commands, commands, 4.5);
  fs::remove_all(expired);
}

/// Every IPv4 UDP frame on the loopback interface to a port of one DDS domain, while it lives
/// (AF_PACKET: needs CAP_NET_RAW). The kernel filters by port, so the other tests' traffic on
/// lo cannot fill the socket's buffer and push this test's frames out; drops() says if any
/// frame was lost all the same.
class LoopbackCapture {
 public:
  explicit LoopbackCapture(int domain) {
    // Protocol 0 takes no frame until bind(): the filter and the buffer are in place first.
    fd_ = socket(AF_PACKET, SOCK_RAW, 0);
    if (fd_ < 0) {
      error_ = std::string("AF_PACKET socket: ") + std::strerror(errno);
      return;
    }
    // RTPS ports of domain d: 7400 + 250 d + offset, offset below 250.
    filterToPorts(static_cast<std::uint32_t>(7400 + 250 * domain),
                  static_cast<std::uint32_t>(7400 + 250 * domain + 249));
    const int buffer_bytes = 32 << 20;
    if (setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &buffer_bytes, sizeof buffer_bytes) != 0) {
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer_bytes, sizeof buffer_bytes);
    }
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_ALL);
    where.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    timeval timeout{0, 50000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
      error_ = std::string("bind to lo: ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { receive(); });
  }
  ~LoopbackCapture() {
    stop();
    if (fd_ >= 0) {
      close(fd_);
    }
  }
  const std::string& error() const { return error_; }
  /// Stops the capture and reads what the kernel still holds: the thread may not have been
  /// scheduled since the last frames arrived.
  void stop() {
    running_ = false;
    if (thread_.joinable()) {
      thread_.join();
      std::vector<char> frame(65536);
      ssize_t n;
      while ((n = recv(fd_, frame.data(), frame.size(), MSG_DONTWAIT)) > 0) {
        captured_.insert(captured_.end(), frame.begin(), frame.begin() + n);
      }
    }
  }
  /// After stop(): true if the bytes occur in any frame.
  bool contains(const void* bytes, std::size_t size) const {
    const auto* b = static_cast<const char*>(bytes);
    return std::search(captured_.begin(), captured_.end(), b, b + size) != captured_.end();
  }
  std::size_t size() const { return captured_.size(); }
  /// Frames the kernel had to drop since the socket opened (the counter resets on reading).
  unsigned drops() {
    tpacket_stats stats{};
    socklen_t length = sizeof stats;
    drops_ +=
        getsockopt(fd_, SOL_PACKET, PACKET_STATISTICS, &stats, &length) == 0 ? stats.tp_drops : 0;
    return drops_;
  }

 private:
  // Classic BPF over the Ethernet frame lo hands a packet socket: IPv4, UDP, first fragment,
  // destination port in [low, high].
  void filterToPorts(std::uint32_t low, std::uint32_t high) {
    sock_filter code[] = {
        BPF_STMT(BPF_LD | BPF_H | BPF_ABS, 12),               // EtherType
        BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, ETH_P_IP, 0, 8),  // IPv4, else drop
        BPF_STMT(BPF_LD | BPF_B | BPF_ABS, 23),               // IP protocol
        BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, IPPROTO_UDP, 0, 6),
        BPF_STMT(BPF_LD | BPF_H | BPF_ABS, 20),  // fragment offset
        BPF_JUMP(BPF_JMP | BPF_JSET | BPF_K, 0x1fff, 4, 0),
        BPF_STMT(BPF_LDX | BPF_B | BPF_MSH, 14),  // X = IP header length
        BPF_STMT(BPF_LD | BPF_H | BPF_IND, 16),   // UDP destination port
        BPF_JUMP(BPF_JMP | BPF_JGE | BPF_K, low, 0, 1),
        BPF_JUMP(BPF_JMP | BPF_JGT | BPF_K, high, 0, 1),
        BPF_STMT(BPF_RET | BPF_K, 0),
        BPF_STMT(BPF_RET | BPF_K, 0x40000),
    };
    sock_fprog program{static_cast<unsigned short>(sizeof code / sizeof code[0]), code};
    if (setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &program, sizeof program) != 0) {
      error_ = std::string("SO_ATTACH_FILTER: ") + std::strerror(errno);
    }
  }
  void receive() {
    std::vector<char> frame(65536);
    while (running_ && captured_.size() < (std::size_t{256} << 20)) {
      const ssize_t n = recv(fd_, frame.data(), frame.size(), 0);
      if (n > 0) {
        captured_.insert(captured_.end(), frame.begin(), frame.begin() + n);
      }
    }
  }
  int fd_ = -1;
  unsigned drops_ = 0;
  std::string error_;
  std::atomic<bool> running_{true};
  std::thread thread_;
  std::vector<char> captured_;
};

// Commands with a known torque from agent_1 to the simulator over UDP on loopback, captured
// from the interface: over secure_udp the torque's IEEE-754 bytes are nowhere on the wire;
// over udp_reliable (the same set without security) the same search finds them.
class SecurityOnTheWire : public Security, public ::testing::WithParamInterface<const char*> {};

TEST_P(SecurityOnTheWire, TorqueBytesAppearOnlyWithoutSecurity) {
  const std::string set = GetParam();
  const bool secure = set == "secure_udp";
  loadProfileSet({kProfiles, set});
  const int domain = test::testDomain();
  LoopbackCapture capture(domain);
  if (!capture.error().empty()) {
    GTEST_SKIP() << "cannot capture loopback traffic here: " << capture.error();
  }
  Participant simulator(domain, identity(set, "simulator"));
  Participant agent(domain, identity(set, "agent_1"));
  Reader<Command> commands = simulator.reader<Command>(topic("command"));
  Writer<Command> agent_commands = agent.writer<Command>(topic("command"));
  const double torque = torqueOfThisTest();
  ASSERT_TRUE(test::waitUntil([&] { return agent_commands.matched() == 1; }, kMatchTimeout_s));
  int taken = 0;
  for (std::uint64_t k = 1; k <= 20; ++k) {
    msg::JointTorqueCommandMsg sent = commandWith(torque, k);
    ASSERT_TRUE(agent_commands.write(sent));
    ASSERT_TRUE(commands.waitForData(10.0));
    msg::JointTorqueCommandMsg got;
    while (commands.take(got) == TakeStatus::kTaken) {
      taken += got.torque()[0] == torque ? 1 : 0;
    }
  }
  capture.stop();
  EXPECT_EQ(taken, 20) << "the reader decoded the torque: the samples did cross";
  ASSERT_GT(capture.size(), 0u) << "nothing captured on lo";
  ASSERT_EQ(capture.drops(), 0u) << "the capture lost frames, so its search proves nothing";
  unsigned char little[8];
  std::memcpy(little, &torque, sizeof little);  // CDR in this host's order (little endian)
  unsigned char big[8];
  std::reverse_copy(little, little + 8, big);
  const bool found = capture.contains(little, 8) || capture.contains(big, 8);
  EXPECT_EQ(found, !secure) << (secure ? "the torque is readable on the wire over " + set
                                       : "the search did not find the plain torque over " + set)
                            << " (" << capture.size() << " bytes captured on the ports of domain "
                            << domain << ")";
}

INSTANTIATE_TEST_SUITE_P(Sets, SecurityOnTheWire, ::testing::Values("secure_udp", "udp_reliable"));

}  // namespace
}  // namespace coop::dds
