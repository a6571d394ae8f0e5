#pragma once
// What one user-given value must be, and the one way a rejected value is told. The scenario
// schema, the experiment files and the command line all check their scalars with a Rule, so the
// same value is refused with the same words wherever it is written:
//
//   "<where>: must be in (0, 3600] s, found '7000'"
//   "<where>: expected a number, found 'soon'"
//   "<where>: must be one of: lockstep, realtime, found 'paused'"
//
// <where> is the file and key path, or the command line's flag. This room knows no file format,
// no middleware and no control law, so every other room may use it.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace coop::parameter {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// The values a number may take: [min, max], either end open.
struct Range {
  double min = -kInfinity;
  double max = kInfinity;
  bool min_open = false;  // (min, ...: min itself is refused
  bool max_open = false;
  const char* why = "";  // the reason for the bounds, for the reader of the table

  bool contains(double v) const noexcept {
    return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  bool bounded() const noexcept { return min > -kInfinity || max < kInfinity; }
  /// "(0, 100] kg", "at least 1 Hz", "any finite number": readable bounds for messages.
  std::string text(const char* unit) const;
};

/// [lo, hi].
constexpr Range closed(double lo, double hi, const char* why = "") {
  return {lo, hi, false, false, why};
}
/// (0, hi]: a positive quantity with a ceiling.
constexpr Range positiveUpTo(double hi, const char* why = "") {
  return {0.0, hi, true, false, why};
}
/// [-limit, limit].
constexpr Range symmetric(double limit, const char* why = "") {
  return {-limit, limit, false, false, why};
}

/// The kinds of scalar a user writes.
enum class Kind {
  kNumber,   // a finite number in `range`
  kInteger,  // a whole number in `range`
  kWord,     // one of `words`
  kText,     // any text (names and paths, checked where they are used)
};

/// What one scalar value must be.
struct Rule {
  Kind kind = Kind::kNumber;
  const char* unit = "";           // SI unit ("" for a ratio, a count or a word)
  Range range;                     // kNumber, kInteger
  std::vector<std::string> words;  // kWord, in their order

  /// What follows "must be" in a message: "in (0, 3600] s", "at least 1 Hz", "one of: a, b".
  std::string mustBe() const;
  /// The accepted values for a table or --help: "(0, 3600] s", "whole numbers in [1, 100]",
  /// "a, b".
  std::string allowed() const;
};

/// A value checked against its rule: `problem` is empty when it is accepted.
struct Checked {
  double number = 0.0;  // kNumber, kInteger
  std::string word;     // kWord, kText: the text as written
  std::string problem;  // "must be in (0, 3600] s, found '7000'"

  bool accepted() const noexcept { return problem.empty(); }
};

/// Reads `written` (a value as the user wrote it: a YAML scalar, a command-line argument) by
/// `rule`.
Checked check(const Rule& rule, const std::string& written);

/// A value as messages quote it: 'as written'.
std::string quoted(const std::string& written);

/// The problem with a value that is not within `rule`, in the one format:
/// "must be <rule.mustBe()>, found <found>". `found` is already quoted (or "a list").
std::string mustBeMessage(const Rule& rule, const std::string& found);

/// One number as the shortest text that reads back to the same double.
std::string shortestText(double value);

/// An enumeration's one word table: its values in order and the function naming each. The words
/// a rule accepts, and the value of a word, both come from it.
template <class Enum, std::size_t N>
struct WordTable {
  Enum values[N];
  const char* (*name)(Enum) noexcept;

  /// The value named `word`; false, `out` untouched, for any other text.
  bool fromWord(const std::string& word, Enum& out) const noexcept {
    for (Enum candidate : values) {
      if (word == name(candidate)) {
        out = candidate;
        return true;
      }
    }
    return false;
  }
  std::vector<std::string> words() const {
    std::vector<std::string> all;
    for (Enum v : values) {
      all.emplace_back(name(v));
    }
    return all;
  }
};

}  // namespace coop::parameter
