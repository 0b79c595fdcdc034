// SPDX-License-Identifier: Apache-2.0
#pragma once
// Reading typed values out of a YAML document with their source lines, for
// the scenario loader (common/scenario). Every read names the field by its
// path and fails with ScenarioError "<origin>:<line>: <field path>: <what>".
//
// Field paths join mapping keys with '.' and index lists from 0:
// `vehicles[2].initial[1]` is the y of the third vehicle's initial pose, and
// `graph.senses.3[0]` the first id that vehicle 3 senses. Lines are 1-based.
//
// yaml-cpp stays behind this header: YAML::Node is only declared here, so
// the schema (schema.hpp) and its users need no yaml-cpp headers.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/types.hpp"

namespace YAML {
class Node;
}  // namespace YAML

namespace shoal::schema {

using YAML::Node;

// ---------------------------------------------------------------- formatting

/// The shortest text that reads back to the same double ("0.1", "1e+06").
std::string FormatNumber(double v);

template <int N>
std::string FormatVector(const Eigen::Matrix<double, N, 1>& v) {
  std::string out = "[";
  for (int k = 0; k < N; ++k) out += (k ? ", " : "") + FormatNumber(v[k]);
  return out + "]";
}

std::string FormatIds(const std::vector<int>& ids);  ///< "[1, 2]"

/// 's' in quotes, cut to 40 characters.
std::string Quote(const std::string& s);

// --------------------------------------------------------------------- paths

std::string Join(const std::string& parent, std::string_view key);  ///< "a" + "b" -> "a.b"
std::string Index(const std::string& parent, std::size_t i);        ///< "a", 2 -> "a[2]"
/// "vehicles[2].initial" -> "vehicles[2]" -> "vehicles" -> "".
std::string Parent(const std::string& path);

// -------------------------------------------------------------------- reader

/// Reads typed values out of YAML nodes and throws ScenarioError with the
/// origin, line and field path. Remembers the line of every field it visits
/// so that later (cross-field) checks can point at it.
class Reader {
 public:
  /// each(index of the key in `keys`, value, child path).
  using KeyHandler = std::function<void(std::size_t, const Node&, const std::string&)>;
  /// each(element, element path, index).
  using ElementHandler = std::function<void(const Node&, const std::string&, std::size_t)>;
  /// each(key node, value, child path).
  using EntryHandler = std::function<void(const Node&, const Node&, const std::string&)>;

  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  const std::string& origin() const { return origin_; }

  [[noreturn]] void FailLine(int line, const std::string& path, const std::string& what) const;
  /// Fails at the line recorded for `path`, or for its nearest recorded parent.
  [[noreturn]] void Fail(const std::string& path, const std::string& what) const;

  void Record(const std::string& path, int line);
  bool Has(const std::string& path) const { return lines_.count(path) != 0; }
  int LineFor(std::string path) const;

  /// Parses `text` as exactly one YAML document that is not empty, records
  /// the root's line under "" and hands the root to `read`. Syntax errors,
  /// a second document and an empty one fail at their line.
  void ReadDocument(const std::string& text, const std::function<void(const Node&)>& read);

  double Number(const Node& n, const std::string& path) const;  ///< finite
  long long Integer(const Node& n, const std::string& path) const;
  int Int(const Node& n, const std::string& path) const;
  std::uint64_t Unsigned(const Node& n, const std::string& path) const;
  bool Bool(const Node& n, const std::string& path) const;  ///< true/True/TRUE, false/...
  std::string String(const Node& n, const std::string& path) const;
  /// Index into `names` of the string at n.
  std::size_t Choice(const Node& n, const std::string& path,
                     std::span<const std::string_view> names) const;

  /// Exactly out.size() numbers, a list; each element's line is recorded.
  void Numbers(const Node& n, const std::string& path, std::span<double> out);
  /// The number of elements when n is a list, else 0 (n.IsScalar: see IsScalar).
  std::size_t ListSize(const Node& n) const;
  bool IsScalar(const Node& n) const;

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const Node& n, const std::string& path) {
    Eigen::Matrix<double, N, 1> v;
    Numbers(n, path, std::span<double>(v.data(), N));
    return v;
  }

  /// Visits each element of a list; each element's line is recorded.
  void List(const Node& n, const std::string& path, const ElementHandler& each);
  std::vector<int> IntList(const Node& n, const std::string& path);

  /// Visits each entry of a mapping, rejecting non-scalar and duplicate keys;
  /// the child path is parent.key, recorded at the key's line.
  void Entries(const Node& n, const std::string& path, const EntryHandler& each);
  /// A mapping with a fixed set of keys; an unknown key is an error that
  /// lists the known ones.
  void Map(const Node& n, const std::string& path, std::span<const std::string_view> keys,
           const KeyHandler& each);
  /// Fails unless parent.key was read.
  void Require(const std::string& parent, std::string_view key) const;

 private:
  std::string origin_;
  std::map<std::string, int> lines_;  // field path -> 1-based line
};

}  // namespace shoal::schema
