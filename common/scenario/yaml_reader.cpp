// SPDX-License-Identifier: Apache-2.0
#include "scenario/yaml_reader.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include "scenario/scenario.hpp"

namespace shoal::schema {

// ---------------------------------------------------------------- formatting

std::string FormatNumber(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

std::string FormatIds(const std::vector<int>& ids) {
  std::string out = "[";
  for (std::size_t k = 0; k < ids.size(); ++k) out += (k ? ", " : "") + std::to_string(ids[k]);
  return out + "]";
}

std::string Quote(const std::string& s) {
  constexpr std::size_t kMax = 40;
  return "'" + (s.size() > kMax ? s.substr(0, kMax) + "..." : s) + "'";
}

// --------------------------------------------------------------------- paths

std::string Join(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string Index(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

std::string Parent(const std::string& path) {
  const auto cut = path.find_last_of(".[");
  return cut == std::string::npos ? std::string() : path.substr(0, cut);
}

namespace {

/// What a node holds, for "expected X, got Y" messages.
std::string Describe(const Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "null (no value)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return (n.Tag() == "!" ? "the quoted string " : "") + Quote(n.Scalar());
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

int LineOf(const Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

// YAML 1.2 core schema spellings of infinity and not-a-number.
bool IsYamlNonFinite(std::string_view s) {
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) s.remove_prefix(1);
  for (std::string_view w : {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"}) {
    if (s == w) return true;
  }
  return false;
}

/// Plain scalars may be numbers; quoted ones ("5") and !!str are strings.
bool MayBeNumber(const Node& n) {
  const std::string& tag = n.Tag();
  return n.IsScalar() &&
         (tag == "?" || tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int");
}

/// Records where each document's first node starts (and nothing else).
class DocumentStarts : public YAML::EventHandler {
 public:
  bool seen = false;
  YAML::Mark first;
  void OnDocumentStart(const YAML::Mark&) override { seen = false; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { Note(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { Note(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Note(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Note(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Note(m);
  }
  void OnMapEnd() override {}

 private:
  void Note(const YAML::Mark& m) {
    if (!seen) first = m;
    seen = true;
  }
};

/// How many YAML documents the text holds (0, 1, or 2 meaning "more"), and
/// where the second starts. Not YAML::LoadAll: yaml-cpp 0.7 loops forever
/// (allocating) on some malformed streams such as ",#", where each call
/// returns a null document without consuming input. A document that starts
/// where the previous one did is that loop: a syntax error.
int CountDocuments(const Reader& r, const std::string& text, YAML::Mark& second) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  int docs = 0;
  YAML::Mark previous;
  previous.pos = -1;
  while (docs < 2 && parser.HandleNextDocument(starts)) {
    if (starts.seen && starts.first.pos == previous.pos) {
      r.FailLine(starts.first.line + 1, "",
                 "YAML syntax error: unexpected content (the parser cannot go on)");
    }
    previous = starts.first;
    if (++docs == 2) second = starts.first;
  }
  return docs;
}

}  // namespace

// -------------------------------------------------------------------- reader

void Reader::FailLine(int line, const std::string& path, const std::string& what) const {
  std::string msg = origin_ + ":" + std::to_string(line > 0 ? line : 1) + ": ";
  if (!path.empty()) msg += path + ": ";
  throw ScenarioError(msg + what);
}

void Reader::Fail(const std::string& path, const std::string& what) const {
  FailLine(LineFor(path), path, what);
}

void Reader::Record(const std::string& path, int line) {
  if (line > 0) lines_.emplace(path, line);
}

int Reader::LineFor(std::string path) const {
  for (;;) {
    const auto it = lines_.find(path);
    if (it != lines_.end()) return it->second;
    if (path.empty()) return 1;
    path = Parent(path);
  }
}

void Reader::ReadDocument(const std::string& text, const std::function<void(const Node&)>& read) {
  Node doc;
  try {
    YAML::Mark second;
    const int docs = CountDocuments(*this, text, second);
    if (docs > 1) {
      FailLine(second.line + 1, "", "more than one YAML document; a scenario holds exactly one");
    }
    if (docs == 1) doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    FailLine(e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (!doc || doc.IsNull()) {
    FailLine(1, "", "the document is empty; expected a mapping with at least name and vehicles");
  }
  Record("", LineOf(doc));
  try {
    read(doc);
  } catch (const YAML::Exception& e) {  // not expected: the reader checks types first
    FailLine(e.mark.line + 1, "", e.msg);
  }
}

double Reader::Number(const Node& n, const std::string& path) const {
  if (!MayBeNumber(n)) Fail(path, "expected a number, got " + Describe(n));
  const std::string& s = n.Scalar();
  if (IsYamlNonFinite(s)) Fail(path, "expected a finite number, got " + s);
  std::string_view v = s;
  if (v.size() > 1 && v.front() == '+' && v[1] != '-' && v[1] != '+') v.remove_prefix(1);
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec == std::errc::result_out_of_range) Fail(path, "number out of range: " + s);
  if (ec != std::errc() || ptr != v.data() + v.size()) {
    Fail(path, "expected a number, got " + Describe(n));
  }
  if (!std::isfinite(x)) Fail(path, "expected a finite number, got " + s);
  return x;
}

long long Reader::Integer(const Node& n, const std::string& path) const {
  if (!MayBeNumber(n)) Fail(path, "expected an integer, got " + Describe(n));
  const std::string& s = n.Scalar();
  long long x = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec == std::errc::result_out_of_range) Fail(path, "integer out of range: " + s);
  if (ec != std::errc() || ptr != s.data() + s.size()) {
    Fail(path, "expected an integer, got " + Describe(n));
  }
  return x;
}

int Reader::Int(const Node& n, const std::string& path) const {
  const long long x = Integer(n, path);
  if (x < INT_MIN || x > INT_MAX) Fail(path, "integer out of range: " + n.Scalar());
  return static_cast<int>(x);
}

std::uint64_t Reader::Unsigned(const Node& n, const std::string& path) const {
  if (!MayBeNumber(n)) Fail(path, "expected a non-negative integer, got " + Describe(n));
  const std::string& s = n.Scalar();
  std::uint64_t x = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec == std::errc::result_out_of_range) Fail(path, "integer out of range: " + s);
  if (ec != std::errc() || ptr != s.data() + s.size()) {
    Fail(path, "expected a non-negative integer, got " + Describe(n));
  }
  return x;
}

bool Reader::Bool(const Node& n, const std::string& path) const {
  if (n.IsScalar() && n.Tag() == "?") {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  Fail(path, "expected true or false, got " + Describe(n));
}

std::string Reader::String(const Node& n, const std::string& path) const {
  if (!n.IsScalar()) Fail(path, "expected a string, got " + Describe(n));
  return n.Scalar();
}

std::size_t Reader::Choice(const Node& n, const std::string& path,
                           std::span<const std::string_view> names) const {
  const std::string s = String(n, path);
  std::string all;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (s == names[k]) return k;
    all += (k ? " | " : "") + std::string(names[k]);
  }
  Fail(path, "expected one of " + all + ", got " + Quote(s));
}

void Reader::Numbers(const Node& n, const std::string& path, std::span<double> out) {
  const std::string shape = "expected a list of " + std::to_string(out.size()) + " numbers, got ";
  if (!n.IsSequence()) Fail(path, shape + Describe(n));
  if (n.size() != out.size()) {
    Fail(path, shape + std::to_string(n.size()) + (n.size() == 1 ? " number" : " numbers"));
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    const Node e = n[k];
    const std::string p = Index(path, k);
    Record(p, LineOf(e));
    out[k] = Number(e, p);
  }
}

std::size_t Reader::ListSize(const Node& n) const { return n.IsSequence() ? n.size() : 0; }

bool Reader::IsScalar(const Node& n) const { return n.IsScalar(); }

void Reader::List(const Node& n, const std::string& path, const ElementHandler& each) {
  if (!n.IsSequence()) Fail(path, "expected a list, got " + Describe(n));
  std::size_t k = 0;
  for (const Node& e : n) {
    const std::string p = Index(path, k);
    Record(p, LineOf(e));
    each(e, p, k++);
  }
}

std::vector<int> Reader::IntList(const Node& n, const std::string& path) {
  std::vector<int> out;
  List(n, path,
       [&](const Node& e, const std::string& p, std::size_t) { out.push_back(Int(e, p)); });
  return out;
}

void Reader::Entries(const Node& n, const std::string& path, const EntryHandler& each) {
  if (!n.IsMap()) Fail(path, "expected a mapping, got " + Describe(n));
  std::set<std::string> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const Node key = it->first;
    const Node value = it->second;
    const int line = LineOf(key);
    if (!key.IsScalar()) FailLine(line, path, "expected a plain key, got " + Describe(key));
    const std::string child = Join(path, key.Scalar());
    if (!seen.insert(key.Scalar()).second) FailLine(line, child, "duplicate key");
    Record(child, line);
    each(key, value, child);
  }
}

void Reader::Map(const Node& n, const std::string& path, std::span<const std::string_view> keys,
                 const KeyHandler& each) {
  Entries(n, path, [&](const Node& key, const Node& value, const std::string& child) {
    const auto k = std::find(keys.begin(), keys.end(), key.Scalar());
    if (k == keys.end()) {
      std::string known;
      for (std::string_view name : keys) known += (known.empty() ? "" : ", ") + std::string(name);
      Fail(child, "unknown key " + Quote(key.Scalar()) + " (known keys: " + known + ")");
    }
    each(static_cast<std::size_t>(k - keys.begin()), value, child);
  });
}

void Reader::Require(const std::string& parent, std::string_view key) const {
  const std::string path = Join(parent, key);
  if (!Has(path)) Fail(path, "required key '" + std::string(key) + "' is missing");
}

}  // namespace shoal::schema
