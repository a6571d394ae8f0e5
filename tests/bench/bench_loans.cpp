// Zero copy against the copy path over data sharing: the cost of one write and of one take of
// the project's largest sample (AgentStateMsg) and its smallest per-period one (the torque
// command), when the writer serializes a sample of its own (copy) or fills one Fast DDS lends
// it from the shared pool (loan), and when the reader deserializes into its own sample (copy)
// or reads the pool's sample in place before copying it out (loan). One writer and one reader
// in two participants of this process, intraprocess delivery off, so the samples take the data
// sharing path the real-time sets use between processes. Each iteration writes one sample,
// waits for it to arrive and takes it; only the write and the take are timed (counters
// write_ns and take_ns, per iteration; the time column adds the delivery).

#include <benchmark/benchmark.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/agentPubSubTypes.h"

namespace {

namespace dds = coop::dds;
namespace fdds = eprosima::fastdds::dds;
namespace msg = coop::msg;
using Clock = std::chrono::steady_clock;

constexpr int kDomain = 231;  // apart from the tests' 10 .. 209 and the runs' defaults

enum class Path : int { kCopy = 0, kLoan = 1 };

template <typename PubSub>
struct DataSharingPair {
  explicit DataSharingPair(const std::string& topic)
      : writer_side(kDomain, qos(1), writer_qos, reader_qos),
        reader_side(kDomain, qos(2), writer_qos, reader_qos),
        writer(writer_side.writer<PubSub>(topic)),
        reader(reader_side.reader<PubSub>(topic)) {
    const auto until = Clock::now() + std::chrono::seconds(20);
    while (writer.matched() < 1 || reader.matched() < 1) {
      if (Clock::now() > until) {
        throw std::runtime_error("bench_loans: the writer and reader of " + topic +
                                 " did not match within 20 s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  fdds::DomainParticipantQos qos(int id) {
    fdds::DomainParticipantQos participant =
        dds::configureTransport(dds::Transport::kDataSharing, writer_qos, reader_qos);
    participant.wire_protocol().participant_id = id;
    return participant;
  }
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  dds::Participant writer_side;
  dds::Participant reader_side;
  dds::Writer<PubSub> writer;
  dds::Reader<PubSub> reader;
};

template <typename PubSub>
void BM_WriteTake(benchmark::State& state) {
  using Message = typename PubSub::type;
  const auto write_path = static_cast<Path>(state.range(0));
  const auto take_path = static_cast<Path>(state.range(1));
  static int pairs = 0;
  DataSharingPair<PubSub> pair("coop_bench_loans/" + std::to_string(++pairs));
  Message own{};
  Message taken{};
  double write_ns = 0.0;
  double take_ns = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    bool written = false;
    if (write_path == Path::kLoan) {
      Message* lent = pair.writer.loan();
      if (lent == nullptr) {
        state.SkipWithError("Fast DDS lent no sample (not data sharing, or the type is not plain)");
        break;
      }
      *lent = own;  // what a node would fill field by field
      written = pair.writer.writeLoan(lent);
    } else {
      written = pair.writer.write(own);
    }
    const auto t1 = Clock::now();
    if (!written || !pair.reader.waitForData(1.0)) {
      state.SkipWithError("a sample was not written or did not arrive within 1 s");
      break;
    }
    const auto t2 = Clock::now();
    const dds::TakeStatus got =
        take_path == Path::kLoan ? pair.reader.takeLoaned(taken) : pair.reader.take(taken);
    const auto t3 = Clock::now();
    if (got != dds::TakeStatus::kTaken) {
      state.SkipWithError("an arrived sample could not be taken");
      break;
    }
    // Not timed: the take that finds the reader empty, after which waitForData waits again.
    if (pair.reader.take(taken) != dds::TakeStatus::kNoSample) {
      state.SkipWithError("a second sample arrived for one written");
      break;
    }
    benchmark::DoNotOptimize(taken);
    write_ns += std::chrono::duration<double, std::nano>(t1 - t0).count();
    take_ns += std::chrono::duration<double, std::nano>(t3 - t2).count();
  }
  state.counters["write_ns"] = benchmark::Counter(write_ns, benchmark::Counter::kAvgIterations);
  state.counters["take_ns"] = benchmark::Counter(take_ns, benchmark::Counter::kAvgIterations);
}

void paths(benchmark::internal::Benchmark* b) {
  b->ArgNames({"loan_write", "loan_take"});
  for (int w : {0, 1}) {
    for (int t : {0, 1}) {
      b->Args({w, t});
    }
  }
  b->UseRealTime();
}

BENCHMARK_TEMPLATE(BM_WriteTake, msg::AgentStateMsgPubSubType)->Apply(paths);
BENCHMARK_TEMPLATE(BM_WriteTake, msg::JointTorqueCommandMsgPubSubType)->Apply(paths);

}  // namespace

BENCHMARK_MAIN();
