// TimeseriesWriter: rows handed over from the step path come out complete, in order, and a
// failed write is reported rather than lost.

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "coop/core/run/timeseries_writer.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

Scenario centralized() {
  return loadScenario(test::sourcePath("scenarios/centralized.yaml"));
}

StepRecord recordAt(const Scenario& s, std::size_t k) {
  StepRecord r;
  r.step = k;
  r.time_s = static_cast<double>(k) * s.controlPeriod();
  r.agents.resize(s.agentCount());
  return r;
}

// 1000 steps are several whole batches and a part one: every row is written, in step order.
TEST(TimeseriesWriter, WritesEveryRowInStepOrder) {
  const Scenario s = centralized();
  const std::string path = std::string(COOP_TEST_TMP_DIR) + "/rows.csv";
  TimeseriesWriter writer(s, path);
  for (std::size_t k = 0; k < 1000; ++k) {
    writer.push(recordAt(s, k));
  }
  writer.finish();
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("time_s,", 0), 0u) << "the header first: " << line;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    EXPECT_DOUBLE_EQ(std::stod(line.substr(0, line.find(','))),
                     static_cast<double>(rows) * s.controlPeriod())
        << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, 1000u);
}

TEST(TimeseriesWriter, AFullDiskIsReportedWithThePath) {
  const Scenario s = centralized();
  TimeseriesWriter writer(s, "/dev/full");
  for (std::size_t k = 0; k < 300; ++k) {
    writer.push(recordAt(s, k));
  }
  try {
    writer.finish();
    FAIL() << "a write to /dev/full was not reported";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/full: write failed (disk full?)");
  }
}

}  // namespace
}  // namespace coop
