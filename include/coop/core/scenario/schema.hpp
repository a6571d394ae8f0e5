#pragma once
// The parameter tables of the configuration files. Each row of a table names one parameter:
// its key, its unit, its physical range (with the reason for it) and where it lives in the
// loaded struct. Loading, `--set` overrides (they edit the file's tree, which is then loaded)
// and the run folder's scenario.yaml all go through the same rows, so a parameter cannot be
// read one way and written back another, and every number gets a range.
//
// Checks that tie several parameters together (alpha = p / q, the graph, the workspace, the
// sensor rate dividing the control rate) stay in the loaders' code, after the tables.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "coop/core/math/types.hpp"
#include "coop/core/parameter/rule.hpp"
#include "coop/core/scenario/yaml_reader.hpp"

namespace coop::schema {

// The ranges and their words are the parameter room's, shared with the experiment files and the
// command line.
using parameter::closed;
using parameter::kInfinity;
using parameter::positiveUpTo;
using parameter::Range;
using parameter::shortestText;
using parameter::symmetric;

/// Two members read and written as one [min, max] list.
struct Interval {
  double* min;
  double* max;
};

template <class Owner, class T>
using Ref = T& (*)(Owner&);
template <class Owner>
using IntervalRef = Interval (*)(Owner&);
/// An enumeration member, read and written as its index in the row's words.
template <class Owner>
struct EnumRef {
  int (*get)(Owner&);
  void (*set)(Owner&, int);
};

/// Where a row's value lives, by its type: the row's kind follows from it.
template <class Owner>
using Binding =
    std::variant<Ref<Owner, double>, Ref<Owner, int>, Ref<Owner, std::uint64_t>, Ref<Owner, bool>,
                 Ref<Owner, std::string>, Ref<Owner, Vec3>, Ref<Owner, Vec6>,
                 Ref<Owner, std::vector<double>>, Ref<Owner, std::vector<int>>,
                 Ref<Owner, std::vector<Vec3>>, Ref<Owner, std::vector<std::vector<double>>>,
                 IntervalRef<Owner>, EnumRef<Owner>>;

/// Words a text or enumeration row accepts, in the enumeration's order; nullptr-terminated.
using Words = const char* const*;

template <class Owner>
struct Field {
  const char* key;
  const char* unit;  // SI unit of each number ("" for a ratio or a count)
  Range range;       // of each number of the value
  Binding<Owner> at;
  Words words = nullptr;  // text and enumerations: the allowed words
  bool optional = false;  // may be absent (keeps the struct's default)
};

/// Accessor of a member for a table row: COOP_SCHEMA_AT(Scenario, object.mass_kg).
#define COOP_SCHEMA_AT(Owner, member) \
  [](Owner & owner) -> auto& {        \
    return owner.member;              \
  }
/// Accessor of an enumeration member: COOP_SCHEMA_ENUM(Scenario, law).
#define COOP_SCHEMA_ENUM(Owner, member)                                                    \
  ::coop::schema::EnumRef<Owner> {                                                         \
    [](Owner& owner) { return static_cast<int>(owner.member); },                           \
        [](Owner& owner, int v) { owner.member = static_cast<decltype(owner.member)>(v); } \
  }

/// Reads every row of `table` present in `node` into `owner`; throws ConfigError naming the file,
/// the key and the value of the first one that is missing, mistyped or out of range.
template <class Owner, std::size_t N>
void readFields(const YamlNode& node, const Field<Owner> (&table)[N], Owner& owner);

/// Writes every row of `table` as `key: value` entries of the open mapping of `out`. The owner
/// is taken by value: the rows' accessors are shared with loading, which writes.
template <class Owner, std::size_t N>
void emitFields(YAML::Emitter& out, const Field<Owner> (&table)[N], Owner owner);

/// The keys of a table and of the sections beside it, for YamlNode::allowOnly.
template <class Owner, std::size_t N>
std::vector<std::string> keysOf(const Field<Owner> (&table)[N],
                                std::initializer_list<const char*> sections = {}) {
  std::vector<std::string> keys;
  for (const Field<Owner>& f : table) {
    keys.emplace_back(f.key);
  }
  keys.insert(keys.end(), sections.begin(), sections.end());
  return keys;
}

/// One row of a table for documentation: key, unit, range and reason.
struct RowDescription {
  std::string key;
  std::string unit;
  std::string range;
  std::string why;
};

// ---- implementation ------------------------------------------------------------------------

namespace detail {

/// Throws "<file>: <key>: must be in <range>, found '<as written>'".
[[noreturn]] void outOfRange(const YamlNode& node, const std::string& key, const YAML::Node& raw,
                             const Range& range, const char* unit);
/// The numbers of a list (a YAML sequence at `key`), each checked against `range`.
std::vector<double> numbersIn(const YamlNode& node, const std::string& key, const Range& range,
                              const char* unit);
/// The rows of a list of lists (`key: [[...], ...]`), `width` numbers each (0: any).
std::vector<std::vector<double>> rowsIn(const YamlNode& node, const std::string& key,
                                        std::size_t width, const Range& range, const char* unit);
/// The index of the text at `key` in `words`; throws listing them.
int wordIndex(const YamlNode& node, const std::string& key, Words words);

void emitNumbers(YAML::Emitter& out, const double* values, std::size_t count);

template <class Owner>
struct ReadRow {
  const YamlNode& node;
  const Field<Owner>& f;
  Owner& owner;

  void check(double v) const {
    if (!f.range.contains(v)) {
      outOfRange(node, f.key, node.raw()[f.key], f.range, f.unit);
    }
  }
  void operator()(Ref<Owner, double> at) const {
    const double v = node.number(f.key);
    check(v);
    at(owner) = v;
  }
  void operator()(Ref<Owner, int> at) const {
    const int v = node.integer(f.key);
    check(v);
    at(owner) = v;
  }
  void operator()(Ref<Owner, std::uint64_t> at) const {
    const double v = node.number(f.key);
    if (v != static_cast<double>(static_cast<std::int64_t>(v)) || !f.range.contains(v)) {
      outOfRange(node, f.key, node.raw()[f.key], f.range, f.unit);
    }
    at(owner) = static_cast<std::uint64_t>(v);
  }
  void operator()(Ref<Owner, bool> at) const { at(owner) = node.boolean(f.key); }
  void operator()(Ref<Owner, std::string> at) const {
    at(owner) = f.words != nullptr ? f.words[wordIndex(node, f.key, f.words)] : node.text(f.key);
  }
  void operator()(EnumRef<Owner> at) const { at.set(owner, wordIndex(node, f.key, f.words)); }
  void operator()(Ref<Owner, Vec3> at) const {
    const std::vector<double> v = numbersIn(node, f.key, f.range, f.unit);
    if (v.size() != 3) {
      node.fail(f.key, "expected 3 numbers [x, y, z], found " + std::to_string(v.size()));
    }
    at(owner) = Vec3(v[0], v[1], v[2]);
  }
  void operator()(Ref<Owner, Vec6> at) const {
    const std::vector<double> v = numbersIn(node, f.key, f.range, f.unit);
    if (v.size() != 6) {
      node.fail(f.key,
                "expected 6 numbers (x, y, z, rx, ry, rz), found " + std::to_string(v.size()));
    }
    at(owner) = Eigen::Map<const Vec6>(v.data());
  }
  void operator()(Ref<Owner, std::vector<double>> at) const {
    at(owner) = numbersIn(node, f.key, f.range, f.unit);
  }
  void operator()(Ref<Owner, std::vector<int>> at) const {
    std::vector<int> values;
    const YAML::Node raw = node.raw()[f.key];
    const std::vector<double> v = numbersIn(node, f.key, f.range, f.unit);
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] != static_cast<double>(static_cast<int>(v[k]))) {
        node.fail(f.key + ("[" + std::to_string(k) + "]"), "expected a whole number in " +
                                                               f.range.text(f.unit) + ", found '" +
                                                               raw[k].Scalar() + "'");
      }
      values.push_back(static_cast<int>(v[k]));
    }
    at(owner) = values;
  }
  void operator()(Ref<Owner, std::vector<Vec3>> at) const {
    std::vector<Vec3> points;
    for (const std::vector<double>& row : rowsIn(node, f.key, 3, f.range, f.unit)) {
      points.emplace_back(row[0], row[1], row[2]);
    }
    at(owner) = points;
  }
  void operator()(Ref<Owner, std::vector<std::vector<double>>> at) const {
    at(owner) = rowsIn(node, f.key, 0, f.range, f.unit);
  }
  void operator()(IntervalRef<Owner> at) const {
    const std::vector<double> v = numbersIn(node, f.key, f.range, f.unit);
    if (v.size() != 2 || !(v[0] <= v[1])) {
      node.fail(f.key, "expected [min, max] with min <= max, each in " + f.range.text(f.unit));
    }
    const Interval i = at(owner);
    *i.min = v[0];
    *i.max = v[1];
  }
};

template <class Owner>
struct EmitRow {
  YAML::Emitter& out;
  const Field<Owner>& f;
  Owner& owner;

  void operator()(Ref<Owner, double> at) const { out << shortestText(at(owner)); }
  void operator()(Ref<Owner, int> at) const { out << at(owner); }
  void operator()(Ref<Owner, std::uint64_t> at) const { out << at(owner); }
  void operator()(Ref<Owner, bool> at) const { out << at(owner); }
  void operator()(Ref<Owner, std::string> at) const { out << at(owner); }
  void operator()(EnumRef<Owner> at) const { out << f.words[at.get(owner)]; }
  void operator()(Ref<Owner, Vec3> at) const { emitNumbers(out, at(owner).data(), 3); }
  void operator()(Ref<Owner, Vec6> at) const { emitNumbers(out, at(owner).data(), 6); }
  void operator()(Ref<Owner, std::vector<double>> at) const {
    emitNumbers(out, at(owner).data(), at(owner).size());
  }
  void operator()(Ref<Owner, std::vector<int>> at) const { out << YAML::Flow << at(owner); }
  void operator()(Ref<Owner, std::vector<Vec3>> at) const {
    out << YAML::BeginSeq;
    for (const Vec3& p : at(owner)) {
      emitNumbers(out, p.data(), 3);
    }
    out << YAML::EndSeq;
  }
  void operator()(Ref<Owner, std::vector<std::vector<double>>> at) const {
    out << YAML::BeginSeq;
    for (const std::vector<double>& row : at(owner)) {
      emitNumbers(out, row.data(), row.size());
    }
    out << YAML::EndSeq;
  }
  void operator()(IntervalRef<Owner> at) const {
    const Interval i = at(owner);
    const double pair[2] = {*i.min, *i.max};
    emitNumbers(out, pair, 2);
  }
};

}  // namespace detail

template <class Owner, std::size_t N>
void readFields(const YamlNode& node, const Field<Owner> (&table)[N], Owner& owner) {
  for (const Field<Owner>& f : table) {
    if (f.optional && !node.has(f.key)) {
      continue;
    }
    std::visit(detail::ReadRow<Owner>{node, f, owner}, f.at);
  }
}

/// allowOnly over the table's keys and `sections`, then readFields.
template <class Owner, std::size_t N>
void readSection(const YamlNode& node, const Field<Owner> (&table)[N], Owner& owner,
                 std::initializer_list<const char*> sections = {}) {
  node.allowOnly(keysOf(table, sections));
  readFields(node, table, owner);
}

template <class Owner, std::size_t N>
void emitFields(YAML::Emitter& out, const Field<Owner> (&table)[N], Owner owner) {
  for (const Field<Owner>& f : table) {
    out << YAML::Key << f.key << YAML::Value;
    std::visit(detail::EmitRow<Owner>{out, f, owner}, f.at);
  }
}

template <class Owner, std::size_t N>
std::vector<RowDescription> describe(const Field<Owner> (&table)[N], const std::string& prefix) {
  std::vector<RowDescription> rows;
  for (const Field<Owner>& f : table) {
    const bool numeric = f.range.min > -kInfinity || f.range.max < kInfinity;
    rows.push_back({prefix + f.key, f.unit, numeric ? f.range.text("") : "", f.range.why});
  }
  return rows;
}

}  // namespace coop::schema
