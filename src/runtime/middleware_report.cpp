#include "coop/runtime/middleware_report.hpp"

#include <algorithm>
#include <map>
#include <string>

#include "coop/middleware/timing.hpp"

namespace coop::runtime {

nlohmann::json nodeMiddlewareReport(const dds::Participant& participant,
                                    const dds::ProcessUsage& at_start, double wall_s,
                                    std::uint64_t periods, bool shared_process) {
  const dds::ProcessUsage usage = dds::processUsage();
  const double cpu_s = usage.cpu_s - at_start.cpu_s;
  const double per_period = periods > 0 ? 1.0 / static_cast<double>(periods) : 0.0;
  return {
      {"topics", participant.readerReport()},
      {"usage",
       {{"cpu_percent", wall_s > 0.0 ? 100.0 * cpu_s / wall_s : 0.0},
        {"cpu_us_per_period", 1e6 * cpu_s * per_period},
        {"wakeups_per_period",
         static_cast<double>(usage.voluntary_switches - at_start.voluntary_switches) * per_period},
        {"preemptions_per_period",
         static_cast<double>(usage.involuntary_switches - at_start.involuntary_switches) *
             per_period},
        {"peak_rss_kib", usage.peak_rss_kib},
        {"shared_process", shared_process}}}};
}

namespace {

struct KindTotals {
  dds::LatencyHistogram one_way;
  dds::LatencyHistogram age;
  double budget_us = 0.0;
  std::uint64_t violations = 0;
  std::uint64_t lost = 0;
  std::uint64_t rejected = 0;
  std::uint64_t liveliness_lost = 0;
  std::uint64_t deadline_missed = 0;
  int readers = 0;
};

void fold(const nlohmann::json& readers, std::map<std::string, KindTotals>& kinds) {
  for (const nlohmann::json& r : readers) {
    KindTotals& k = kinds[r.at("kind").get<std::string>()];
    k.one_way.merge(dds::LatencyHistogram::fromJson(r.at("histogram")));
    k.age.merge(dds::LatencyHistogram::fromJson(r.at("age_histogram")));
    k.budget_us = std::max(k.budget_us, r.at("latency_budget_us").get<double>());
    k.violations += r.at("budget_violations").get<std::uint64_t>();
    k.lost += r.at("samples_lost").get<std::uint64_t>();
    // Absent from the statistics of an older node program.
    k.rejected += r.value("samples_rejected", std::uint64_t{0});
    k.liveliness_lost += r.value("liveliness_lost", std::uint64_t{0});
    k.deadline_missed += r.at("deadline_missed").get<std::uint64_t>();
    ++k.readers;
  }
}

nlohmann::json toJson(const std::map<std::string, KindTotals>& kinds) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [kind, k] : kinds) {
    out[kind] = {{"one_way_us", k.one_way.summary()},
                 {"histogram", k.one_way.toJson()},
                 {"age_at_take_us", k.age.summary()},
                 {"age_histogram", k.age.toJson()},
                 {"latency_budget_us", k.budget_us},
                 {"budget_violations", k.violations},
                 {"samples_lost", k.lost},
                 {"samples_rejected", k.rejected},
                 {"liveliness_lost", k.liveliness_lost},
                 {"deadline_missed", k.deadline_missed},
                 {"readers", k.readers}};
  }
  return out;
}

}  // namespace

nlohmann::json summarizeMiddleware(const nlohmann::json& nodes) {
  std::map<std::string, KindTotals> control;
  std::map<std::string, KindTotals> recorder;
  nlohmann::json usage = nlohmann::json::object();
  for (const auto& [node, report] : nodes.items()) {
    if (!report.is_object() || !report.contains("topics")) {
      continue;  // a node that did not report (an older statistics file)
    }
    fold(report.at("topics"), node == "recorder" ? recorder : control);
    usage[node] = report.at("usage");
  }
  return {{"topics", toJson(control)}, {"recorder_topics", toJson(recorder)}, {"nodes", usage}};
}

}  // namespace coop::runtime
