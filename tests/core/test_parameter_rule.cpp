// parameter::Rule: what a value must be and the one way a refused value is told, without any file
// format (the scenario, experiment and command-line tests check the same words end to end).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "coop/core/parameter/rule.hpp"

namespace coop::parameter {
namespace {

const Rule kTimeout{Kind::kNumber, "s", positiveUpTo(3600.0), {}};
const Rule kDepth{Kind::kInteger, "", closed(1, 10000), {}};
const Rule kMode{Kind::kWord, "", {}, {"lockstep", "realtime"}};

TEST(ParameterRule, AcceptsAValueInsideItsRule) {
  EXPECT_TRUE(check(kTimeout, "20").accepted());
  EXPECT_DOUBLE_EQ(check(kTimeout, "0.5").number, 0.5);
  EXPECT_DOUBLE_EQ(check(kTimeout, "3.6e3").number, 3600.0);
  EXPECT_DOUBLE_EQ(check(kDepth, "64").number, 64.0);
  EXPECT_EQ(check(kMode, "realtime").word, "realtime");
  EXPECT_TRUE(check(Rule{Kind::kText, "", {}, {}}, "any text at all").accepted());
}

TEST(ParameterRule, RefusesAValueOutsideItsRangeNamingTheRangeAndTheValue) {
  EXPECT_EQ(check(kTimeout, "0").problem, "must be in (0, 3600] s, found '0'");
  EXPECT_EQ(check(kTimeout, "7000").problem, "must be in (0, 3600] s, found '7000'");
  EXPECT_EQ(check(kDepth, "0").problem, "must be in [1, 10000], found '0'");
  const Rule one_sided{Kind::kNumber, "Hz", Range{0.0, kInfinity, true}, {}};
  EXPECT_EQ(check(one_sided, "-1").problem, "must be above 0 Hz, found '-1'");
}

TEST(ParameterRule, RefusesAValueOfTheWrongKind) {
  EXPECT_EQ(check(kTimeout, "soon").problem, "expected a finite number, found 'soon'");
  EXPECT_EQ(check(kDepth, "2.5").problem, "expected a whole number, found '2.5'");
  EXPECT_EQ(check(kMode, "paused").problem, "must be one of: lockstep, realtime, found 'paused'");
}

// strtod alone would read each of these as a number; none is one as written.
TEST(ParameterRule, ANumberIsTheWholeTextAndFinite) {
  for (const char* written : {"", " 5", "5 ", "5x", "inf", "nan", "1e999"}) {
    EXPECT_FALSE(check(kTimeout, written).accepted()) << "'" << written << "'";
  }
}

TEST(ParameterRule, TellsWhatItAcceptsForTablesAndHelp) {
  EXPECT_EQ(kTimeout.allowed(), "(0, 3600] s");
  EXPECT_EQ(kDepth.allowed(), "whole numbers in [1, 10000]");
  EXPECT_EQ(kMode.allowed(), "lockstep, realtime");
  EXPECT_EQ(Rule{}.allowed(), "any finite number");
}

enum class Colour { kRed, kBlue };
const char* colourName(Colour c) noexcept {
  return c == Colour::kRed ? "red" : "blue";
}

TEST(ParameterRule, AWordTableGivesTheWordsAndTheValueOfEach) {
  constexpr WordTable<Colour, 2> colours{{Colour::kRed, Colour::kBlue}, colourName};
  EXPECT_EQ(colours.words(), (std::vector<std::string>{"red", "blue"}));
  Colour c = Colour::kRed;
  EXPECT_TRUE(colours.fromWord("blue", c));
  EXPECT_EQ(c, Colour::kBlue);
  EXPECT_FALSE(colours.fromWord("green", c));
  EXPECT_EQ(c, Colour::kBlue) << "a refused word leaves the value as it was";
}

TEST(ParameterRule, ShortestTextReadsBackToTheSameNumber) {
  EXPECT_EQ(shortestText(0.1), "0.1");
  EXPECT_EQ(shortestText(3600000.0), "3600000");
  EXPECT_EQ(std::stod(shortestText(1.0 / 3.0)), 1.0 / 3.0);
}

}  // namespace
}  // namespace coop::parameter
