#pragma once
// A DDS participant with its publisher, subscriber and topics, and typed writer/reader handles
// that count deadline misses and matches. The participant owns every entity it creates: handles
// are valid while it lives.

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/middleware/wire_type.hpp"

namespace coop::dds {

namespace fdds = eprosima::fastdds::dds;

/// The remote writers and readers discovery announced, per topic name: an endpoint that stays
/// unmatched although its peer was discovered is a matching problem (QoS, security), one whose
/// peer never was is a discovery problem. Fast DDS calls it from its discovery threads.
class RemoteEndpoints final : public compat::DiscoveryListener {
 public:
  void onEndpoint(fdds::DomainParticipant* self, const compat::GuidPrefix& remote,
                  const std::string& topic, bool is_writer, compat::Discovery what) override;
  void onParticipant(const compat::GuidPrefix& remote, const std::string& name,
                     compat::Discovery what) override;
  void onAuthentication(const compat::GuidPrefix& remote, bool authorized) override;
  int writers(const std::string& topic) const;
  int readers(const std::string& topic) const;
  int participants() const;
  /// Whether the participant `remote` is discovered (or authenticated) and not yet removed.
  bool knows(const compat::GuidPrefix& remote) const;
  /// How many of `endpoints` (each a matched endpoint's participant) belong to nodes of a run
  /// (isRunNodeName): the rest are listeners outside it.
  int ofRunNodes(const std::vector<compat::GuidPrefix>& endpoints) const;
  int authenticated() const;
  /// The longest time a participant discovered and not gone, neither authenticated nor refused,
  /// has waited for its handshake, in seconds; 0 when none waits.
  double longestUnauthenticatedS() const;

 private:
  struct Remote {
    std::chrono::steady_clock::time_point discovered;
    bool authenticated = false;
    bool refused = false;
    bool run_node = false;
  };
  mutable std::mutex mutex_;
  std::map<compat::GuidPrefix, Remote> participants_;
  std::map<std::string, int> writers_;
  std::map<std::string, int> readers_;
};

/// The participants of an endpoint's matched remote endpoints, one entry per endpoint, kept
/// from the matched callbacks (Fast DDS 2.9.1 does not implement get_matched_subscriptions).
class MatchedParticipants {
 public:
  void update(int count_change, const fdds::InstanceHandle_t& endpoint) {
    const compat::GuidPrefix prefix = compat::participantOf(endpoint);
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_change > 0) {
      prefixes_.push_back(prefix);
    } else if (count_change < 0) {
      const auto it = std::find(prefixes_.begin(), prefixes_.end(), prefix);
      if (it != prefixes_.end()) {
        prefixes_.erase(it);
      }
    }
  }
  std::vector<compat::GuidPrefix> list() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return prefixes_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<compat::GuidPrefix> prefixes_;
};

/// Counts what Fast DDS reports about a writer, from its own threads.
class WriterStatus final : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_participants.update(s.current_count_change, s.last_subscription_handle);
    matched.store(s.current_count);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& s) override {
    deadline_missed.store(static_cast<std::uint64_t>(s.total_count));
  }
  std::atomic<int> matched{0};
  MatchedParticipants matched_participants;
  std::atomic<std::uint64_t> deadline_missed{0};
};

class ReaderStatus final : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader*) override {
    {
      std::lock_guard<std::mutex> lock(arrival_mutex);
      ++arrivals;
    }
    arrival.notify_all();
    if (on_data) {
      on_data();
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    matched_participants.update(s.current_count_change, s.last_publication_handle);
    matched.store(s.current_count);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    deadline_missed.store(static_cast<std::uint64_t>(s.total_count));
  }
  /// Fast DDS reports a sample lost when a best-effort reader sees a gap in the writer's
  /// sequence numbers (a sample the network dropped), or a reliable one gives a sample up.
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    samples_lost.store(static_cast<std::uint64_t>(s.total_count));
  }
  /// A matched writer's liveliness lapsed (its lease passed without an assertion: the writer's
  /// process is gone or stalled) or came back. Only with a finite liveliness lease.
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    alive_writers.store(s.alive_count);
    not_alive_writers.store(s.not_alive_count);
    if (s.not_alive_count_change > 0) {
      liveliness_lost.fetch_add(static_cast<std::uint64_t>(s.not_alive_count_change));
    }
  }
  /// A taken sample's timing, on the wall clock (one host, or synchronized clocks): its
  /// one-way latency (writer's source timestamp to the reader's reception) and its age when
  /// taken, which adds the taking thread's own schedule and is what the controller acts on. The
  /// age is checked against the topic's latency budget: Fast DDS 2.9 carries the budget as
  /// metadata only, so this is where it is checked and counted. Called by the taking thread
  /// only.
  void recordTiming(const fdds::SampleInfo& info) noexcept {
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    const auto& source = info.source_timestamp;
    const auto& received = info.reception_timestamp;
    const double age_us = 1e6 * static_cast<double>(now.tv_sec - source.seconds()) +
                          1e-3 * (static_cast<double>(now.tv_nsec) - source.nanosec());
    const double latency_us = 1e6 * static_cast<double>(received.seconds() - source.seconds()) +
                              1e-3 * (static_cast<double>(received.nanosec()) - source.nanosec());
    one_way.add(latency_us);
    age_at_take.add(age_us);
    budget_violations += latency_budget_us > 0.0 && age_us > latency_budget_us ? 1 : 0;
  }
  std::atomic<int> matched{0};
  MatchedParticipants matched_participants;
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> samples_lost{0};
  std::atomic<int> alive_writers{0};
  std::atomic<int> not_alive_writers{0};
  std::atomic<std::uint64_t> liveliness_lost{0};  // lapses seen over the run
  std::uint64_t samples_rejected = 0;  // counted by the taking thread: its codec refused them
  std::string topic;
  double latency_budget_us = 0.0;  // 0: none declared
  LatencyHistogram one_way;        // source timestamp to reception [us]
  LatencyHistogram age_at_take;    // source timestamp to the take [us]
  std::uint64_t budget_violations = 0;
  /// Called from Fast DDS's delivering thread (the writer's own, for intraprocess delivery)
  /// when a sample arrives. Set it before any sample can flow; it must not block.
  std::function<void()> on_data;
  /// Samples delivered so far (guarded by arrival_mutex), signalled on `arrival`; and their
  /// count when a take last found the reader empty (the taking thread's). Reader::waitForData
  /// waits on these rather than on Fast DDS's unread count, which drifts (Reader::waitForData).
  std::uint64_t arrivals = 0;
  std::mutex arrival_mutex;
  std::condition_variable arrival;
  std::uint64_t arrivals_when_empty = 0;
};

/// What a reader knows of the writers it matched: how many, and their liveliness.
struct WriterLiveness {
  int matched = 0;
  int alive = 0;      // writers whose lease is current
  int not_alive = 0;  // matched writers whose lease lapsed
};

/// What a take found. Fast DDS waits a bounded time for its history's lock; a take it gives up
/// on is not an empty reader, and a caller that treats it as one can strand a sample.
enum class TakeStatus {
  kTaken,
  kNoSample,
  kLockTimeout,
};

template <typename PubSub>
class Writer {
 public:
  using Message = typename PubSub::type;
  Writer(fdds::DataWriter* writer, const WriterStatus* status) : writer_(writer), status_(status) {}
  /// False when Fast DDS did not take the sample. It throws when a shared-memory lock's owner
  /// died: a data-sharing reader killed while it held its notification mutex leaves that locked
  /// (Fast DDS 2.9.1), and the writer's next sample times out on it. The sample is then not
  /// sent and the writer goes on, rather than ending its process from a noexcept path.
  bool write(Message& sample) noexcept {
    try {
      return compat::ok(writer_->write(&sample));
    } catch (const std::exception&) {
      return false;
    }
  }
  /// A sample of Fast DDS's own pool to fill and hand to writeLoan: with data sharing and a
  /// plain type, the reader's pool itself, so the write neither serializes nor copies. nullptr
  /// when Fast DDS lends none (another transport, or every loan outstanding).
  Message* loan() noexcept {
    void* sample = nullptr;
    try {
      return compat::ok(writer_->loan_sample(sample)) ? static_cast<Message*>(sample) : nullptr;
    } catch (const std::exception&) {
      return nullptr;
    }
  }
  /// Writes a sample from loan(), which ends the loan whether or not Fast DDS took it.
  bool writeLoan(Message* sample) noexcept {
    try {
      if (compat::ok(writer_->write(sample))) {
        return true;
      }
      void* unsent = sample;
      writer_->discard_loan(unsent);
    } catch (const std::exception&) {
    }
    return false;
  }
  int matched() const noexcept { return status_->matched.load(); }
  /// The participant of each matched reader (Participant::matchedRunNodes counts them).
  std::vector<compat::GuidPrefix> matchedParticipants() const {
    return status_->matched_participants.list();
  }
  std::uint64_t deadlineMissed() const noexcept { return status_->deadline_missed.load(); }
  /// Reliable writers: blocks up to timeout_s until every matched reader has acknowledged what
  /// was written, so a writer deleted after its last sample does not take it along. True when
  /// all were acknowledged (always, for best effort).
  bool waitForAcknowledgments(double timeout_s) noexcept {
    return compat::ok(writer_->wait_for_acknowledgments(compat::Duration(timeout_s)));
  }
  fdds::DataWriter* raw() const noexcept { return writer_; }

 private:
  fdds::DataWriter* writer_;
  const WriterStatus* status_;
};

template <typename PubSub>
class Reader {
 public:
  using Message = typename PubSub::type;
  Reader(fdds::DataReader* reader, ReaderStatus* status) : reader_(reader), status_(status) {}

  /// Takes the oldest unread sample with data (samples that only announce a disposed or
  /// unregistered instance are skipped).
  TakeStatus take(Message& sample) noexcept {
    return takeUsable([&](bool& usable) {
      fdds::SampleInfo info;
      const compat::ReturnCode rc = reader_->take_next_sample(&sample, &info);
      usable = rc == compat::kOk && info.valid_data;
      if (usable) {
        status_->recordTiming(info);
      }
      return rc;
    });
  }
  /// As take, through a loan of Fast DDS's history: with data sharing and a type plain for the
  /// reader (compat::takesInPlace) the sample is read in the writer's shared pool, not
  /// deserialized. Copies it into `sample` and returns the loan; a sample the writer overwrote
  /// meanwhile is not taken.
  TakeStatus takeLoaned(Message& sample) noexcept {
    return takeUsable([&](bool& usable) {
      fdds::LoanableSequence<Message> data;
      fdds::SampleInfoSeq infos;
      const compat::ReturnCode rc = reader_->take(data, infos, 1);
      if (rc != compat::kOk) {
        return rc;
      }
      usable = infos[0].valid_data &&
               (!compat::takesInPlace(*reader_) || reader_->is_sample_valid(&data[0], &infos[0]));
      if (usable) {
        sample = data[0];
        status_->recordTiming(infos[0]);
      }
      reader_->return_loan(data, infos);
      return rc;
    });
  }
  /// Takes every unread sample, keeping the newest in `sample`; true when one was taken. A lock
  /// timeout ends the drain like an empty reader: what is left is taken next period.
  bool takeNewest(Message& sample) noexcept {
    bool any = false;
    while (take(sample) == TakeStatus::kTaken) {
      any = true;
    }
    return any;
  }
  /// Blocks up to timeout_s until a sample may be there to take: one arrived after the last
  /// take that found the reader empty (at once if none was tried since the last arrival). Not
  /// Fast DDS's wait_for_unread_message: with data sharing and two writers on a topic of depth
  /// one, 2.9.1's unread count stays above zero with nothing left to take, and that wait
  /// returns at once for good, so a loop waiting on it spins (tests/middleware/
  /// test_reader_wait.cpp). True when a sample arrived.
  bool waitForData(double timeout_s) noexcept {
    std::unique_lock<std::mutex> lock(status_->arrival_mutex);
    return status_->arrival.wait_for(
        lock, std::chrono::duration<double>(std::max(0.0, timeout_s)),
        [this] { return status_->arrivals != status_->arrivals_when_empty; });
  }
  int matched() const noexcept { return status_->matched.load(); }
  /// The participant of each matched writer (Participant::matchedRunNodes counts them).
  std::vector<compat::GuidPrefix> matchedParticipants() const {
    return status_->matched_participants.list();
  }
  std::uint64_t deadlineMissed() const noexcept { return status_->deadline_missed.load(); }
  /// Samples delivered to this reader so far.
  std::uint64_t arrivals() const noexcept {
    std::lock_guard<std::mutex> lock(status_->arrival_mutex);
    return status_->arrivals;
  }
  WriterLiveness liveness() const noexcept {
    return {status_->matched.load(), status_->alive_writers.load(),
            status_->not_alive_writers.load()};
  }
  /// The caller refused a taken sample (its validation failed): counted per topic in the
  /// reader report. From the taking thread only.
  void countRejected() noexcept { ++status_->samples_rejected; }
  std::uint64_t rejected() const noexcept { return status_->samples_rejected; }
  /// See ReaderStatus::on_data.
  void onData(std::function<void()> callback) { status_->on_data = std::move(callback); }
  fdds::DataReader* raw() const noexcept { return reader_; }

 private:
  /// Calls take_one(usable) until it takes a usable sample, finds the reader empty or times out
  /// on its lock; a taken sample that is not usable (no data, overwritten) is skipped.
  template <typename TakeOne>
  TakeStatus takeUsable(TakeOne take_one) noexcept {
    const std::uint64_t arrived = arrivals();  // before the take: a later one wakes the wait
    for (;;) {
      bool usable = false;
      const compat::ReturnCode rc = take_one(usable);
      if (rc == compat::kOk) {
        if (usable) {
          return TakeStatus::kTaken;
        }
        continue;
      }
      if (rc == compat::kTimeout) {
        return TakeStatus::kLockTimeout;
      }
      status_->arrivals_when_empty = arrived;
      return TakeStatus::kNoSample;
    }
  }

  fdds::DataReader* reader_;
  ReaderStatus* status_;
};

class Participant {
 public:
  /// From a profile set already loaded with loadProfileSet. Throws ProfileError naming the set
  /// when Fast DDS cannot create it.
  Participant(int domain_id, const ProfileSelection& profiles);
  /// From explicit QoS (tests, the raw ping-pong baseline).
  Participant(int domain_id, const fdds::DomainParticipantQos& participant_qos,
              const fdds::DataWriterQos& writer_qos, const fdds::DataReaderQos& reader_qos);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <typename PubSub>
  Writer<PubSub> writer(const std::string& topic_name) {
    fdds::Topic* topic = topicFor(topic_name, fdds::TypeSupport(new WireType<PubSub>()));
    auto status = std::make_unique<WriterStatus>();
    fdds::DataWriter* w = publisher_->create_datawriter(topic, writerQos(topic_name), status.get());
    check(w != nullptr, "data writer", topic_name);
    const WriterStatus* handle = status.get();
    writer_statuses_.push_back(std::move(status));
    return Writer<PubSub>(w, handle);
  }

  /// A reader of `topic_name`. Unless `wakes`, Fast DDS makes no data-available callback for
  /// it: nothing may wait on its data (waitForData, onData), its owner polls it with take.
  template <typename PubSub>
  Reader<PubSub> reader(const std::string& topic_name, bool wakes = true) {
    fdds::Topic* topic = topicFor(topic_name, fdds::TypeSupport(new WireType<PubSub>()));
    auto status = std::make_unique<ReaderStatus>();
    const fdds::DataReaderQos qos = readerQos(topic_name);
    status->topic = topic_name;
    status->latency_budget_us = 1e-3 * static_cast<double>(qos.latency_budget().duration.to_ns());
    fdds::StatusMask mask = fdds::StatusMask::all();
    if (!wakes) {
      mask >> fdds::StatusMask::data_available();
    }
    fdds::DataReader* r = subscriber_->create_datareader(topic, qos, status.get(), mask);
    check(r != nullptr, "data reader", topic_name);
    ReaderStatus* handle = status.get();
    reader_statuses_.push_back(std::move(status));
    return Reader<PubSub>(r, handle);
  }

  /// Deletes every reader now, while the writers they heard are still there; their Reader
  /// handles must not take afterwards (their statistics stay). A reader deleted after a writer
  /// it heard had left crashed its process inside Fast DDS, on 2.9.1 and 3.1.2, when its topic
  /// had had a second writer (docs/faults.md, Bad samples).
  void closeReaders();

  fdds::DomainParticipant* raw() const noexcept { return participant_; }
  /// Remote writers (readers) of `topic_name` that discovery announced and did not remove.
  int discoveredWriters(const std::string& topic_name) const {
    return remote_->writers(topic_name);
  }
  int discoveredReaders(const std::string& topic_name) const {
    return remote_->readers(topic_name);
  }
  /// How many of an endpoint's matches are endpoints of a run's nodes (participants named by
  /// runNodeName), not of a listener outside the run: discovery's wait counts these, since a
  /// monitor or a second vendor's reader on a topic would otherwise fill a count a node's
  /// reader was still to fill, and that node would miss the first samples (docs/faults.md).
  template <typename Endpoint>
  int matchedRunNodes(const Endpoint& endpoint) const {
    return remote_->ofRunNodes(endpoint.matchedParticipants());
  }
  /// "3 other participants discovered" (secure sets: ", 2 authenticated"), for the same errors.
  std::string discoveryText() const;
  /// Whether this participant's writers carry a liveliness lease that finds a dead writer; its
  /// peers, made from the same profile selection, then carry one too, so a node may judge them
  /// by their leases rather than by their silence.
  bool leaseFindsDeadWriters() const noexcept;
  /// Secure sets: how long the slowest handshake with a discovered participant has gone on
  /// without authenticating it, in seconds (0 for other sets).
  double handshakeWaitS() const {
    return identity_.empty() ? 0.0 : remote_->longestUnauthenticatedS();
  }

  /// Every reader's timing: [{"topic", "kind", "one_way_us" (summary), "histogram",
  /// "age_at_take_us" (summary), "age_histogram",
  /// "latency_budget_us", "budget_violations", "samples_lost", "samples_rejected",
  /// "liveliness_lost", "deadline_missed"}]. After the
  /// run (the counts are read without the taking threads' synchronization).
  nlohmann::json readerReport() const;

 private:
  /// A topic's QoS: its profile (refined per kind where the file says so) with the run's
  /// overrides, or the explicit QoS.
  fdds::DataWriterQos writerQos(const std::string& topic_name) const;
  fdds::DataReaderQos readerQos(const std::string& topic_name) const;
  /// A set's profile for a topic: NAME.<kind>.writer when the file defines it, else
  /// NAME.writer; <kind> is the topic name's last part ("state" of coop/agent_1/state).
  std::string writerProfile(const std::string& topic_name) const;
  std::string readerProfile(const std::string& topic_name) const;
  void createPublisherAndSubscriber();
  fdds::Topic* topicFor(const std::string& name, fdds::TypeSupport type);
  void check(bool ok, const char* what, const std::string& topic) const;
  /// " with the QoS overrides field=value ..." for an error message; "" without overrides.
  std::string overridesText() const;
  /// " with the security identity 'NAME' ..." for an error message; "" for other sets.
  std::string identityText() const;

  std::string profile_name_;  // empty: explicit QoS
  std::string profile_file_;
  QosOverride overrides_;
  std::string identity_;  // secure sets: the participant's security identity
  fdds::DataWriterQos writer_qos_;
  fdds::DataReaderQos reader_qos_;
  // Declared before participant_: the listener outlives the participant it listens to.
  std::unique_ptr<RemoteEndpoints> remote_ = std::make_unique<RemoteEndpoints>();
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::vector<std::unique_ptr<WriterStatus>> writer_statuses_;
  std::vector<std::unique_ptr<ReaderStatus>> reader_statuses_;
};

}  // namespace coop::dds
