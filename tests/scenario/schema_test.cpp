// SPDX-License-Identifier: Apache-2.0
// Tests of the schema walker (common/scenario/schema.hpp) on a small table of
// its own: defaults kept, unknown keys, wrong types, each kind of range,
// required keys, the Markdown reference; and of the scenario schema's
// tables: every default in its range, every key in the reference.

#include "scenario/schema.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/scenario_schema.hpp"

namespace shoal {
namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;

struct Inner {
  double gain = 2.0;
};

struct Item {
  int id = 0;
  Vector2d at{1.0, -1.0};
};

enum class Mode { kSlow, kFast };

struct Demo {
  double rate_hz = 10.0;
  double fraction = 0.25;
  double angle_deg = 90.0;
  double limit = -3.0;
  int count = 3;
  bool on = true;
  std::string label = "demo";
  Mode mode = Mode::kSlow;
  Vector2d scale{1.0, 2.0};
  Vector2d drift = Vector2d::Zero();
  Inner inner;
  std::vector<Item> items;
};

const schema::Section<Inner>& InnerTable() {
  using F = schema::Fields<Inner>;
  static const schema::Section<Inner> table(
      "A nested mapping.", {F::Number("gain", &Inner::gain, schema::NonNegative(), "N", "a gain")});
  return table;
}

const schema::Section<Item>& ItemTable() {
  using F = schema::Fields<Item>;
  static const schema::Section<Item> table(
      "One item of a list.",
      {F::Integer("id", &Item::id, schema::AtLeast(1), "", "its number").Required(),
       F::Vector<2>("at", &Item::at, "[x, y]", schema::Range(), "m", "where it is")});
  return table;
}

const schema::Section<Demo>& DemoTable() {
  using F = schema::Fields<Demo>;
  static const schema::Section<Demo> table(
      "The top level of the demo.",
      {F::Number("rate_hz", &Demo::rate_hz, schema::Positive(), "Hz", "how often"),
       F::Number("fraction", &Demo::fraction, schema::Interval(0, 1, false, true), "", "a share"),
       F::Number("angle_deg", &Demo::angle_deg, schema::Interval(0, 180, true, true), "deg",
                 "an opening"),
       F::Number("limit", &Demo::limit, schema::Range{.hi = 0.0, .open_hi = true}, "", "below 0"),
       F::Integer("count", &Demo::count, schema::Closed(1, 8), "", "how many"),
       F::Flag("on", &Demo::on, "switched on"), F::Text("label", &Demo::label, true, "a name"),
       F::Choice("mode", &Demo::mode,
                 std::vector<std::pair<std::string_view, Mode>>{
                     {"slow", Mode::kSlow}, {"fast", Mode::kFast}, {"quick", Mode::kFast}},
                 "`quick` is `fast`"),
       F::Vector<2>("scale", &Demo::scale, "[a, b]", schema::Positive(), "", "per axis"),
       F::Vector<2>("drift", &Demo::drift, "[vx, vy]", schema::MaxNorm(1.0), "m/s", "slow"),
       F::Nested("inner", &Demo::inner, InnerTable(), "see below"),
       F::ListOf("items", &Demo::items, ItemTable(), "any number")});
  return table;
}

Demo Read(const std::string& text) {
  schema::Reader r("t.yaml");
  Demo d;
  r.ReadDocument(text, [&](const schema::Node& root) { DemoTable().Read(r, root, "", d); });
  return d;
}

/// The ScenarioError message for a text that must not load ("" if it loads).
std::string ErrorOf(const std::string& text) {
  try {
    Read(text);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("schema: keys not given keep the struct's defaults, given ones are read",
          "[scenario][schema]") {
  const Demo d = Read("on: true\n");
  const Demo want;
  CHECK(d.rate_hz == want.rate_hz);
  CHECK(d.fraction == want.fraction);
  CHECK(d.count == want.count);
  CHECK(d.label == want.label);
  CHECK(d.mode == want.mode);
  CHECK(d.scale == want.scale);
  CHECK(d.inner.gain == want.inner.gain);
  CHECK(d.items.empty());

  const Demo s = Read(
      "rate_hz: 5\nfraction: 0\nangle_deg: 179.9\nlimit: -0.5\ncount: 8\non: false\n"
      "label: x\nmode: quick\nscale: [3, 4]\ndrift: [0.6, -0.8]\ninner: {gain: 0}\n"
      "items: [{id: 2}, {id: 1, at: [5, 6]}]\n");
  CHECK(s.rate_hz == 5.0);
  CHECK(s.fraction == 0.0);
  CHECK(s.angle_deg == 179.9);
  CHECK(s.limit == -0.5);
  CHECK(s.count == 8);
  CHECK_FALSE(s.on);
  CHECK(s.label == "x");
  CHECK(s.mode == Mode::kFast);
  CHECK(s.scale == Vector2d(3, 4));
  CHECK(s.drift == Vector2d(0.6, -0.8));
  CHECK(s.inner.gain == 0.0);
  REQUIRE(s.items.size() == 2);
  CHECK(s.items[0].id == 2);
  CHECK(s.items[0].at == Item{}.at);  // a list element starts from the element's defaults
  CHECK(s.items[1].at == Vector2d(5, 6));
}

TEST_CASE("schema: an unknown key is named with its line and the known keys",
          "[scenario][schema]") {
  CHECK_THAT(ErrorOf("rate_hz: 5\nrate: 1\n"),
             Equals("t.yaml:2: rate: unknown key 'rate' (known keys: rate_hz, fraction, "
                    "angle_deg, limit, count, on, label, mode, scale, drift, inner, items)"));
  CHECK_THAT(ErrorOf("inner:\n  gian: 1\n"),
             Equals("t.yaml:2: inner.gian: unknown key 'gian' (known keys: gain)"));
  CHECK_THAT(ErrorOf("items:\n  - {id: 1}\n  - {id: 2, where: [0, 0]}\n"),
             Equals("t.yaml:3: items[1].where: unknown key 'where' (known keys: id, at)"));
  CHECK_THAT(ErrorOf("count: 1\ncount: 2\n"), Equals("t.yaml:2: count: duplicate key"));
}

TEST_CASE("schema: a value of the wrong type is named with what was expected",
          "[scenario][schema]") {
  CHECK_THAT(ErrorOf("rate_hz: fast\n"),
             Equals("t.yaml:1: rate_hz: expected a number, got 'fast'"));
  CHECK_THAT(ErrorOf("\ncount: 2.5\n"), Equals("t.yaml:2: count: expected an integer, got '2.5'"));
  CHECK_THAT(ErrorOf("on: 1\n"), Equals("t.yaml:1: on: expected true or false, got '1'"));
  CHECK_THAT(ErrorOf("label: [a]\n"), Equals("t.yaml:1: label: expected a string, got a list"));
  CHECK_THAT(ErrorOf("mode: medium\n"),
             Equals("t.yaml:1: mode: expected one of slow | fast | quick, got 'medium'"));
  CHECK_THAT(ErrorOf("scale: [1, 2, 3]\n"),
             Equals("t.yaml:1: scale: expected a list of 2 numbers, got 3 numbers"));
  CHECK_THAT(ErrorOf("inner: 3\n"), Equals("t.yaml:1: inner: expected a mapping, got '3'"));
  CHECK_THAT(ErrorOf("items: {id: 1}\n"),
             Equals("t.yaml:1: items: expected a list, got a mapping"));
  CHECK_THAT(ErrorOf("rate_hz: .inf\n"),
             Equals("t.yaml:1: rate_hz: expected a finite number, got .inf"));
}

TEST_CASE("schema: each kind of range, at and beyond its ends", "[scenario][schema]") {
  // (0, inf): open below.
  CHECK_THAT(ErrorOf("rate_hz: 0\n"), Equals("t.yaml:1: rate_hz: must be > 0, got 0"));
  CHECK(Read("rate_hz: 1e-9\n").rate_hz == 1e-9);
  // [0, 1): closed below, open above.
  CHECK_THAT(ErrorOf("fraction: 1\n"), Equals("t.yaml:1: fraction: must be in [0, 1), got 1"));
  CHECK_THAT(ErrorOf("fraction: -0.1\n"),
             Equals("t.yaml:1: fraction: must be in [0, 1), got -0.1"));
  CHECK(Read("fraction: 0.999\n").fraction == 0.999);
  // (0, 180): open at both ends.
  CHECK_THAT(ErrorOf("angle_deg: 0\n"), Equals("t.yaml:1: angle_deg: must be in (0, 180), got 0"));
  CHECK_THAT(ErrorOf("angle_deg: 180\n"),
             Equals("t.yaml:1: angle_deg: must be in (0, 180), got 180"));
  // (-inf, 0): open above only.
  CHECK_THAT(ErrorOf("limit: 0\n"), Equals("t.yaml:1: limit: must be < 0, got 0"));
  // [1, 8] on an int: both ends allowed.
  CHECK_THAT(ErrorOf("count: 0\n"), Equals("t.yaml:1: count: must be in [1, 8], got 0"));
  CHECK_THAT(ErrorOf("count: 9\n"), Equals("t.yaml:1: count: must be in [1, 8], got 9"));
  CHECK(Read("count: 1\n").count == 1);
  CHECK(Read("count: 8\n").count == 8);
  // Each element of a list of numbers, at its own path and line.
  CHECK_THAT(ErrorOf("scale:\n  - 1\n  - 0\n"), Equals("t.yaml:3: scale[1]: must be > 0, got 0"));
  // The norm of a vector: 1 exactly is allowed.
  CHECK(Read("drift: [0, -1]\n").drift == Vector2d(0, -1));
  CHECK_THAT(ErrorOf("drift: [0.6, 0.9]\n"),
             Contains("t.yaml:1: drift: norm must be <= 1, got 1.08"));
  // A nested section and a list element have their own ranges.
  CHECK_THAT(ErrorOf("inner: {gain: -1}\n"), Equals("t.yaml:1: inner.gain: must be >= 0, got -1"));
  CHECK_THAT(ErrorOf("items: [{id: 0}]\n"), Equals("t.yaml:1: items[0].id: must be >= 1, got 0"));
  // A string that must not be empty.
  CHECK_THAT(ErrorOf("label: ''\n"), Equals("t.yaml:1: label: must not be empty"));
}

TEST_CASE("schema: a required key that is missing is named at its section", "[scenario][schema]") {
  CHECK_THAT(ErrorOf("items:\n  - {id: 1}\n  - {at: [0, 0]}\n"),
             Equals("t.yaml:3: items[1].id: required key 'id' is missing"));
}

TEST_CASE("schema: range texts", "[scenario][schema]") {
  CHECK(schema::Any().Text().empty());
  CHECK(schema::Positive().Text() == "> 0");
  CHECK(schema::NonNegative().Text() == ">= 0");
  CHECK(schema::AtLeast(1).Text() == ">= 1");
  CHECK(schema::Closed(0, 60).Text() == "in [0, 60]");
  CHECK(schema::Interval(0, 1, true, false).Text() == "in (0, 1]");
  CHECK(schema::Range{.hi = 5}.Text() == "<= 5");
  CHECK(schema::Closed(0, 60).Reference() == "[0, 60]");
  CHECK(schema::MaxNorm(1.5).Reference() == "norm <= 1.5");
  CHECK(schema::Range{.lo = 0, .max_norm = 2}.Reference() == ">= 0; norm <= 2");
}

TEST_CASE("schema: a default out of its range is found", "[scenario][schema]") {
  const schema::Reader r("defaults");
  CHECK_NOTHROW(DemoTable().CheckDefaults(r, "", Demo{}));
  Demo bad;
  bad.fraction = 1.0;
  CHECK_THROWS_WITH(DemoTable().CheckDefaults(r, "", bad),
                    Contains("fraction: must be in [0, 1), got 1"));
  bad = Demo{};
  bad.inner.gain = -1;
  CHECK_THROWS_WITH(DemoTable().CheckDefaults(r, "", bad), Contains("inner.gain: must be >= 0"));
}

TEST_CASE("schema: the Markdown reference lists every key with its default, range and unit",
          "[scenario][schema]") {
  const schema::SectionDoc doc = DemoTable().Describe(Demo{}, "");
  const std::string md = schema::Markdown(doc, "# Demo\n");
  INFO(md);
  CHECK(md.starts_with("# Demo\n\n## Top level\n\nThe top level of the demo.\n"));
  CHECK_THAT(
      md, Contains("| key | type | default | range | unit | what |\n|---|---|---|---|---|---|\n"));
  CHECK_THAT(md, Contains("| `rate_hz` | number | 10 | > 0 | Hz | how often |\n"));
  CHECK_THAT(md, Contains("| `fraction` | number | 0.25 | [0, 1) |  | a share |\n"));
  CHECK_THAT(md, Contains("| `count` | int | 3 | [1, 8] |  | how many |\n"));
  CHECK_THAT(md, Contains("| `on` | bool | true |  |  | switched on |\n"));
  CHECK_THAT(md, Contains("| `label` | string | `demo` | not empty |  | a name |\n"));
  // '|' inside a cell is escaped.
  CHECK_THAT(md, Contains("| `mode` | `slow` \\| `fast` \\| `quick` | `slow` |  |  | "));
  CHECK_THAT(md, Contains("| `scale` | [a, b] | [1, 2] | > 0 |  | per axis |\n"));
  CHECK_THAT(md, Contains("| `drift` | [vx, vy] | [0, 0] | norm <= 1 | m/s | slow |\n"));
  CHECK_THAT(md, Contains("| `inner` | mapping, see [`inner`](#inner) |"));
  CHECK_THAT(md, Contains("| `items` | list of mappings, see [`items[]`](#items) | [] |"));
  CHECK_THAT(md, Contains("\n## `inner`\n\nA nested mapping.\n"));
  CHECK_THAT(md, Contains("| `gain` | number | 2 | >= 0 | N | a gain |\n"));
  CHECK_THAT(md, Contains("\n## `items[]`\n\nOne item of a list.\n"));
  CHECK_THAT(md, Contains("| `id` | int | required | >= 1 |  | its number |\n"));
  CHECK_THAT(md, Contains("| `at` | [x, y] | [1, -1] |  | m | where it is |\n"));

  const std::vector<std::string> want = {
      "rate_hz", "fraction", "angle_deg", "limit", "count",      "on",         "label",     "mode",
      "scale",   "drift",    "inner",     "items", "inner.gain", "items[].id", "items[].at"};
  CHECK(schema::KeyPaths(doc) == want);
}

namespace {

/// The keys of each section of a Markdown reference: heading -> keys.
std::map<std::string, std::vector<std::string>> TablesOf(const std::string& md) {
  std::map<std::string, std::vector<std::string>> out;
  std::istringstream in(md);
  std::string line, heading;
  while (std::getline(in, line)) {
    if (line.starts_with("## ")) heading = line.substr(3);
    if (line.starts_with("| `")) {
      const auto end = line.find('`', 3);
      out[heading].push_back(line.substr(3, end - 3));
    }
  }
  return out;
}

/// Each section printed once: heading -> its keys, from the schema itself.
void SectionsOf(const schema::SectionDoc& s, std::set<const void*>& seen,
                std::map<std::string, std::vector<std::string>>& out) {
  if (!seen.insert(s.id).second) return;
  std::vector<std::string>& keys = out[s.path.empty() ? "Top level" : "`" + s.path + "`"];
  for (const schema::KeyDoc& k : s.keys) keys.push_back(k.key);
  for (const schema::SectionDoc& c : s.children) SectionsOf(c, seen, out);
}

}  // namespace

TEST_CASE("scenario schema: the reference has a table for every section, a row for every key",
          "[scenario][schema]") {
  const schema::SectionDoc doc = DescribeScenarioSchema();
  std::set<const void*> seen;
  std::map<std::string, std::vector<std::string>> want;
  SectionsOf(doc, seen, want);
  const std::map<std::string, std::vector<std::string>> got = TablesOf(ScenarioReferenceMarkdown());
  CHECK(got == want);
  // Spot checks against the keys the loader reads (scenario_test.cpp), and
  // one key with everything: faults.rearm_fresh_s.
  for (const char* section : {"Top level", "`rates`", "`vehicles[]`", "`reference`",
                              "`reference.depth_changes[]`", "`controller`", "`formation.shape`",
                              "`formation.changes[]`", "`channel.acoustic`", "`faults`"}) {
    CAPTURE(section);
    CHECK(got.count(section) == 1);
  }
  const std::vector<std::string> paths = schema::KeyPaths(doc);
  for (const char* key : {"name", "vehicles[].offset", "graph.senses", "controller.w_bound",
                          "formation.changes[].shape.kind", "channel.own_state.rate_hz",
                          "onboard.own_state_prediction", "faults.rearm_fresh_s"}) {
    CAPTURE(key);
    CHECK(std::find(paths.begin(), paths.end(), key) != paths.end());
  }
  CHECK_THAT(ScenarioReferenceMarkdown(),
             Contains("| `rearm_fresh_s` | number | 0.5 | [0, 60] | s | "));
}

TEST_CASE("scenario schema: every default lies in its own range", "[scenario][schema]") {
  const schema::Reader r("defaults");
  CHECK_NOTHROW(ScenarioSchema().CheckDefaults(r, "", Scenario{}));
}

}  // namespace shoal
