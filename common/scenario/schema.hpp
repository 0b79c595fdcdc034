// SPDX-License-Identifier: Apache-2.0
#pragma once
// A declarative schema for YAML sections read into plain structs: one table
// per section, one entry per key, each entry bound to the struct member it
// fills. The loader walks the table to read the keys, to reject unknown ones
// and to check ranges; the reference (docs/scenario-reference.md) is printed
// from the same table. A key therefore lives in one place: its default is
// the struct member's initialiser, read through the entry's accessor, and its
// range and documentation are in the entry.
//
//   using F = schema::Fields<RatesSpec>;
//   const schema::Section<RatesSpec> rates("How often things happen.", {
//       F::Number("control_hz", &RatesSpec::control_hz, schema::Positive(), "Hz", "controller
//       rate"),
//       ...});
//   rates.Read(reader, node, "rates", scenario.rates);
//
// An accessor is a pointer to member or a callable `[](auto& x) -> auto& {...}`
// that works on const and non-const objects alike. Checks that need more than
// one key (d_in < d_out, the sensing graph, ...) are not entries' business:
// they run on the filled struct (common/scenario/scenario.cpp).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scenario/yaml_reader.hpp"

namespace shoal::schema {

// --------------------------------------------------------------------- range

/// The values a number may take, or each element of a list of numbers: a
/// lower and an upper bound, each inclusive or exclusive or absent (±inf),
/// and for a vector a largest Euclidean norm.
struct Range {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo = -kInf;
  double hi = kInf;
  bool open_lo = false;
  bool open_hi = false;
  double max_norm = kInf;

  bool Contains(double v) const;
  /// "> 0", ">= 1", "<= 30", "in [0, 60]", "in (0, 1]"; "" for any value.
  std::string Text() const;
  /// As the reference shows it: Text() without "in ", and the norm bound.
  std::string Reference() const;
};

inline Range Any() { return {}; }
inline Range Positive() { return {.lo = 0.0, .open_lo = true}; }
inline Range NonNegative() { return {.lo = 0.0}; }
inline Range AtLeast(double lo) { return {.lo = lo}; }
inline Range Closed(double lo, double hi) { return {.lo = lo, .hi = hi}; }
/// [lo, hi], or open at either end.
inline Range Interval(double lo, double hi, bool open_lo, bool open_hi) {
  return {.lo = lo, .hi = hi, .open_lo = open_lo, .open_hi = open_hi};
}
inline Range MaxNorm(double n) { return {.max_norm = n}; }

/// Fail at `path` unless the value is in range: "must be <range>, got <v>".
void CheckNumber(const Reader& r, const std::string& path, const Range& range, double v);
void CheckInteger(const Reader& r, const std::string& path, const Range& range, long long v);
/// Each element at path[k], then the norm at path.
void CheckNumbers(const Reader& r, const std::string& path, const Range& range,
                  std::span<const double> v);

// ------------------------------------------------------------- documentation

/// One key as the reference shows it.
struct KeyDoc {
  std::string key;
  std::string type;           ///< "number", "[x, y]", "`a` | `b`", "mapping", ...
  std::string default_value;  ///< from a default-constructed struct; "" when none
  std::string range;          ///< Range::Reference(), or what else is checked per key
  std::string unit;
  std::string doc;  ///< one line: what it is, and rules that involve other keys
  bool required = false;
  int child = -1;  ///< index into SectionDoc::children of the section it holds
};

/// One section as the reference shows it, with the sections its keys hold.
struct SectionDoc {
  std::string path;          ///< "" for the top level, "rates", "vehicles[]", ...
  std::string doc;           ///< what the section is
  const void* id = nullptr;  ///< the Section object: a shared one is printed once
  std::vector<KeyDoc> keys;  ///< in the order of the table
  std::vector<SectionDoc> children;
};

/// The reference as Markdown: `preamble`, then a table per section, the top
/// level first, each section's own sections after it (depth first, in table
/// order); a section used at several places is printed at the first.
std::string Markdown(const SectionDoc& root, const std::string& preamble);

/// Every key's path: "rates.control_hz", "vehicles[].id", ...
std::vector<std::string> KeyPaths(const SectionDoc& root);

// --------------------------------------------------------------- the entries

/// The whole struct, as an accessor: for a section whose keys live in
/// several members of the struct that holds it.
inline constexpr auto kSelf = [](auto& s) -> auto& { return s; };

/// One key of a section of T.
template <typename T>
struct Entry {
  KeyDoc doc;  ///< default_value and child are filled by the section
  /// Reads the value at `path`, checks its range and stores it in the T.
  std::function<void(Reader&, const Node&, const std::string&, T&)> read;
  /// The value in a T, as the reference shows a default ("" for none).
  std::function<std::string(const T&)> show;
  /// Checks the value in a T, as read does (empty: nothing to check).
  std::function<void(const Reader&, const std::string&, const T&)> check;
  /// The section the key holds, described with the defaults of a T.
  std::function<SectionDoc(const T&, const std::string&)> child;

  /// The key must be given.
  Entry Required() && {
    doc.required = true;
    return std::move(*this);
  }
};

/// The table of one section of T: reads a mapping into a T.
template <typename T>
class Section {
 public:
  Section(std::string doc, std::vector<Entry<T>> entries)
      : doc_(std::move(doc)), entries_(std::move(entries)) {
    for (const Entry<T>& e : entries_) keys_.push_back(e.doc.key);
  }
  Section(const Section&) = delete;  // keys_ views entries_
  Section& operator=(const Section&) = delete;

  /// Reads the mapping at `path` into `out`: each key given through its
  /// entry; an unknown key or a missing required one fails. Keys not given
  /// keep the value `out` has (a default-constructed struct: its defaults).
  void Read(Reader& r, const Node& n, const std::string& path, T& out) const {
    r.Map(n, path, keys_, [&](std::size_t k, const Node& value, const std::string& child) {
      entries_[k].read(r, value, child, out);
    });
    for (const Entry<T>& e : entries_) {
      if (e.doc.required) r.Require(path, e.doc.key);
    }
  }

  /// This section and the ones it holds, with the defaults in `defaults`.
  SectionDoc Describe(const T& defaults, const std::string& path) const {
    SectionDoc out{path, doc_, this, {}, {}};
    for (const Entry<T>& e : entries_) {
      KeyDoc k = e.doc;
      if (e.show) k.default_value = e.show(defaults);
      if (e.child) {
        k.child = static_cast<int>(out.children.size());
        out.children.push_back(e.child(defaults, Join(path, k.key)));
      }
      out.keys.push_back(std::move(k));
    }
    return out;
  }

  /// Checks every key that is not required as the loader would, with the
  /// values in `defaults` (and a new element for each list of sections).
  void CheckDefaults(const Reader& r, const std::string& path, const T& defaults) const {
    for (const Entry<T>& e : entries_) {
      if (!e.doc.required && e.check) e.check(r, Join(path, e.doc.key), defaults);
    }
  }

 private:
  std::string doc_;
  std::vector<Entry<T>> entries_;
  std::vector<std::string_view> keys_;
};

/// Factories of the entries of a section of T.
template <typename T>
struct Fields {
  static Entry<T> Make(std::string key, std::string type, std::string range, std::string unit,
                       std::string doc) {
    Entry<T> e;
    e.doc.key = std::move(key);
    e.doc.type = std::move(type);
    e.doc.range = std::move(range);
    e.doc.unit = std::move(unit);
    e.doc.doc = std::move(doc);
    return e;
  }

  /// A finite number in `range`.
  template <typename Acc>
  static Entry<T> Number(std::string key, Acc acc, Range range, std::string unit, std::string doc) {
    Entry<T> e = Make(std::move(key), "number", range.Reference(), std::move(unit), std::move(doc));
    e.check = [acc, range](const Reader& r, const std::string& p, const T& t) {
      CheckNumber(r, p, range, std::invoke(acc, t));
    };
    e.read = [acc, check = e.check](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.Number(n, p);
      check(r, p, t);
    };
    e.show = [acc](const T& t) { return FormatNumber(std::invoke(acc, t)); };
    return e;
  }

  /// An int in `range`.
  template <typename Acc>
  static Entry<T> Integer(std::string key, Acc acc, Range range, std::string unit,
                          std::string doc) {
    Entry<T> e = Make(std::move(key), "int", range.Reference(), std::move(unit), std::move(doc));
    e.check = [acc, range](const Reader& r, const std::string& p, const T& t) {
      CheckInteger(r, p, range, std::invoke(acc, t));
    };
    e.read = [acc, check = e.check](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.Int(n, p);
      check(r, p, t);
    };
    e.show = [acc](const T& t) { return std::to_string(std::invoke(acc, t)); };
    return e;
  }

  /// An unsigned 64-bit integer, any value.
  template <typename Acc>
  static Entry<T> Unsigned(std::string key, Acc acc, std::string doc) {
    Entry<T> e = Make(std::move(key), "unsigned int", "", "", std::move(doc));
    e.read = [acc](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.Unsigned(n, p);
    };
    e.show = [acc](const T& t) { return std::to_string(std::invoke(acc, t)); };
    return e;
  }

  template <typename Acc>
  static Entry<T> Flag(std::string key, Acc acc, std::string doc) {
    Entry<T> e = Make(std::move(key), "bool", "", "", std::move(doc));
    e.read = [acc](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.Bool(n, p);
    };
    e.show = [acc](const T& t) { return std::invoke(acc, t) ? "true" : "false"; };
    return e;
  }

  /// A string; `non_empty`: "" is an error.
  template <typename Acc>
  static Entry<T> Text(std::string key, Acc acc, bool non_empty, std::string doc) {
    Entry<T> e = Make(std::move(key), "string", non_empty ? "not empty" : "", "", std::move(doc));
    if (non_empty) {
      e.check = [acc](const Reader& r, const std::string& p, const T& t) {
        if (std::invoke(acc, t).empty()) r.Fail(p, "must not be empty");
      };
    }
    e.read = [acc, check = e.check](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.String(n, p);
      if (check) check(r, p, t);
    };
    e.show = [acc](const T& t) {
      const std::string& s = std::invoke(acc, t);
      return s.empty() ? std::string() : "`" + s + "`";
    };
    return e;
  }

  /// One of a fixed set of names, each standing for a value of the member
  /// (an enum, a bool, a string); a value may have several names (aliases).
  template <typename Acc, typename V>
  static Entry<T> Choice(std::string key, Acc acc, std::vector<std::pair<std::string_view, V>> map,
                         std::string doc) {
    std::vector<std::string_view> names;
    std::vector<V> values;
    std::string type;
    for (const auto& [name, value] : map) {
      type += (type.empty() ? "`" : " | `") + std::string(name) + "`";
      names.push_back(name);
      values.push_back(value);
    }
    Entry<T> e = Make(std::move(key), std::move(type), "", "", std::move(doc));
    e.read = [acc, names, values](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = values[r.Choice(n, p, names)];
    };
    e.show = [acc, names, values](const T& t) {
      for (std::size_t k = 0; k < values.size(); ++k) {
        if (values[k] == std::invoke(acc, t)) return "`" + std::string(names[k]) + "`";
      }
      return std::string();
    };
    return e;
  }

  /// A list of exactly N numbers, each in `range` (and their norm).
  template <int N, typename Acc>
  static Entry<T> Vector(std::string key, Acc acc, std::string type, Range range, std::string unit,
                         std::string doc) {
    Entry<T> e =
        Make(std::move(key), std::move(type), range.Reference(), std::move(unit), std::move(doc));
    e.check = [acc, range](const Reader& r, const std::string& p, const T& t) {
      const Eigen::Matrix<double, N, 1>& v = std::invoke(acc, t);
      CheckNumbers(r, p, range, std::span<const double>(v.data(), N));
    };
    e.read = [acc, check = e.check](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.Vector<N>(n, p);
      check(r, p, t);
    };
    e.show = [acc](const T& t) { return FormatVector<N>(std::invoke(acc, t)); };
    return e;
  }

  /// As Vector, or one number standing for all N.
  template <int N, typename Acc>
  static Entry<T> VectorOrNumber(std::string key, Acc acc, Range range, std::string unit,
                                 std::string doc) {
    Entry<T> e = Vector<N>(std::move(key), acc, std::to_string(N) + " numbers, or one for all",
                           range, std::move(unit), std::move(doc));
    e.read = [acc, check = e.check](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) =
          r.IsScalar(n) ? Eigen::Matrix<double, N, 1>::Constant(r.Number(n, p)) : r.Vector<N>(n, p);
      check(r, p, t);
    };
    return e;
  }

  /// A list of vehicle ids (a std::vector<int>); what they must be is a
  /// cross-field check.
  template <typename Acc>
  static Entry<T> Ids(std::string key, Acc acc, std::string doc) {
    Entry<T> e = Make(std::move(key), "[ids]", "", "", std::move(doc));
    e.read = [acc](Reader& r, const Node& n, const std::string& p, T& t) {
      std::invoke(acc, t) = r.IntList(n, p);
    };
    e.show = [acc](const T& t) { return FormatIds(std::invoke(acc, t)); };
    return e;
  }

  /// A list of points of N numbers (a std::vector of Eigen vectors).
  template <int N, typename Acc>
  static Entry<T> Points(std::string key, Acc acc, std::string type, std::string unit,
                         std::string doc) {
    Entry<T> e = Make(std::move(key), std::move(type), "", std::move(unit), std::move(doc));
    e.read = [acc](Reader& r, const Node& n, const std::string& p, T& t) {
      auto& points = std::invoke(acc, t);
      points.clear();
      r.List(n, p, [&](const Node& x, const std::string& q, std::size_t) {
        points.push_back(r.Vector<N>(x, q));
      });
    };
    e.show = [acc](const T& t) { return std::invoke(acc, t).empty() ? "[]" : ""; };
    return e;
  }

  /// A mapping read by its own section into the member.
  template <typename U, typename Acc>
  static Entry<T> Nested(std::string key, Acc acc, const Section<U>& sub, std::string doc) {
    Entry<T> e = Make(std::move(key), "mapping", "", "", std::move(doc));
    e.read = [acc, &sub](Reader& r, const Node& n, const std::string& p, T& t) {
      sub.Read(r, n, p, std::invoke(acc, t));
    };
    e.check = [acc, &sub](const Reader& r, const std::string& p, const T& t) {
      sub.CheckDefaults(r, p, std::invoke(acc, t));
    };
    e.child = [acc, &sub](const T& t, const std::string& p) {
      return sub.Describe(std::invoke(acc, t), p);
    };
    return e;
  }

  /// A list of mappings, each read by `sub` into a new element of the
  /// member (a std::vector<U>, emptied first).
  template <typename U, typename Acc>
  static Entry<T> ListOf(std::string key, Acc acc, const Section<U>& sub, std::string doc) {
    Entry<T> e = Make(std::move(key), "list of mappings", "", "", std::move(doc));
    e.read = [acc, &sub](Reader& r, const Node& n, const std::string& p, T& t) {
      std::vector<U>& list = std::invoke(acc, t);
      list.clear();
      r.List(n, p, [&](const Node& x, const std::string& q, std::size_t) {
        sub.Read(r, x, q, list.emplace_back());
      });
    };
    e.check = [&sub](const Reader& r, const std::string& p, const T&) {
      sub.CheckDefaults(r, p + "[]", U{});
    };
    e.child = [&sub](const T&, const std::string& p) { return sub.Describe(U{}, p + "[]"); };
    e.show = [acc](const T& t) { return std::invoke(acc, t).empty() ? "[]" : ""; };
    return e;
  }
};

}  // namespace shoal::schema
