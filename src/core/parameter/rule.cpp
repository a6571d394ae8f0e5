#include "coop/core/parameter/rule.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace coop::parameter {
namespace {

std::string readable(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

std::string joined(const std::vector<std::string>& words) {
  std::string list;
  for (const std::string& w : words) {
    list += (list.empty() ? "" : ", ") + w;
  }
  return list;
}

// The whole text as one finite number; strtod alone would take "5x" as 5 and " 5" as 5.
bool finiteNumber(const std::string& text, double& out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())) != 0) {
    return false;
  }
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out);
}

}  // namespace

std::string Range::text(const char* unit) const {
  std::string t;
  if (!bounded()) {
    t = "any finite number";
  } else if (max == kInfinity) {
    t = (min_open ? "above " : "at least ") + readable(min);
  } else if (min == -kInfinity) {
    t = (max_open ? "below " : "at most ") + readable(max);
  } else {
    t = (min_open ? "(" : "[") + readable(min) + ", " + readable(max) + (max_open ? ")" : "]");
  }
  return unit != nullptr && *unit != '\0' ? t + " " + unit : t;
}

std::string Rule::mustBe() const {
  switch (kind) {
    case Kind::kWord:
      return "one of: " + joined(words);
    case Kind::kText:
      return "text";
    case Kind::kNumber:
    case Kind::kInteger:
      break;
  }
  // "in [a, b]" reads well; "in at least 1" does not.
  const bool two_sided = range.min > -kInfinity && range.max < kInfinity;
  return (two_sided ? "in " : "") + range.text(unit);
}

std::string Rule::allowed() const {
  switch (kind) {
    case Kind::kWord:
      return joined(words);
    case Kind::kText:
      return "text";
    case Kind::kInteger:
      return "whole numbers in " + range.text(unit);
    case Kind::kNumber:
      break;
  }
  return range.text(unit);
}

std::string quoted(const std::string& written) {
  return "'" + written + "'";
}

std::string mustBeMessage(const Rule& rule, const std::string& found) {
  return "must be " + rule.mustBe() + ", found " + found;
}

Checked check(const Rule& rule, const std::string& written) {
  Checked c;
  c.word = written;
  switch (rule.kind) {
    case Kind::kText:
      return c;
    case Kind::kWord:
      for (const std::string& w : rule.words) {
        if (w == written) {
          return c;
        }
      }
      c.problem = mustBeMessage(rule, quoted(written));
      return c;
    case Kind::kNumber:
    case Kind::kInteger:
      break;
  }
  const bool whole = rule.kind == Kind::kInteger;
  if (!finiteNumber(written, c.number) || (whole && std::floor(c.number) != c.number)) {
    c.problem = std::string(whole ? "expected a whole number" : "expected a finite number") +
                ", found " + quoted(written);
  } else if (!rule.range.contains(c.number)) {
    c.problem = mustBeMessage(rule, quoted(written));
  }
  return c;
}

std::string shortestText(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace coop::parameter
