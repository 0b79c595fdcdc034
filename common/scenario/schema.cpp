// SPDX-License-Identifier: Apache-2.0
#include "scenario/schema.hpp"

#include <cctype>
#include <cmath>
#include <map>
#include <set>

namespace shoal::schema {

// --------------------------------------------------------------------- range

bool Range::Contains(double v) const {
  return (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
}

std::string Range::Text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (open_lo ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (open_hi ? ")" : "]");
  }
  if (has_lo) return (open_lo ? "> " : ">= ") + FormatNumber(lo);
  if (has_hi) return (open_hi ? "< " : "<= ") + FormatNumber(hi);
  return "";
}

std::string Range::Reference() const {
  std::string text = Text();
  if (text.starts_with("in ")) text.erase(0, 3);
  if (std::isfinite(max_norm)) {
    text += (text.empty() ? "" : "; ") + std::string("norm <= ") + FormatNumber(max_norm);
  }
  return text;
}

void CheckNumber(const Reader& r, const std::string& path, const Range& range, double v) {
  if (!range.Contains(v)) r.Fail(path, "must be " + range.Text() + ", got " + FormatNumber(v));
}

void CheckInteger(const Reader& r, const std::string& path, const Range& range, long long v) {
  if (!range.Contains(static_cast<double>(v))) {
    r.Fail(path, "must be " + range.Text() + ", got " + std::to_string(v));
  }
}

void CheckNumbers(const Reader& r, const std::string& path, const Range& range,
                  std::span<const double> v) {
  double squares = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    CheckNumber(r, Index(path, k), range, v[k]);
    squares += v[k] * v[k];
  }
  const double norm = std::sqrt(squares);
  if (norm > range.max_norm) {
    r.Fail(path, "norm must be <= " + FormatNumber(range.max_norm) + ", got " + FormatNumber(norm));
  }
}

// ------------------------------------------------------------------ markdown

namespace {

/// A table cell: '|' escaped (GitHub Markdown splits cells on it, even in code).
std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string Heading(const SectionDoc& s) {
  return s.path.empty() ? std::string("Top level") : "`" + s.path + "`";
}

/// GitHub's anchor for a heading: lower case, spaces to '-', only letters,
/// digits, '-' and '_' kept.
std::string Anchor(const std::string& heading) {
  std::string out;
  for (const char c : heading) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '_') out += static_cast<char>(std::tolower(u));
    if (c == ' ') out += '-';
  }
  return out;
}

/// The heading each section is printed under: the first place it appears,
/// in the order Print visits them.
void AssignHeadings(const SectionDoc& s, std::map<const void*, std::string>& headings) {
  if (!headings.emplace(s.id, Heading(s)).second) return;
  for (const SectionDoc& c : s.children) AssignHeadings(c, headings);
}

void Print(const SectionDoc& s, const std::map<const void*, std::string>& headings,
           std::set<const void*>& printed, std::string& out) {
  if (!printed.insert(s.id).second) return;
  out += "\n## " + Heading(s) + "\n\n";
  if (!s.doc.empty()) out += s.doc + "\n\n";
  out += "| key | type | default | range | unit | what |\n";
  out += "|---|---|---|---|---|---|\n";
  for (const KeyDoc& k : s.keys) {
    std::string type = k.type;
    if (k.child >= 0) {
      const std::string& h = headings.at(s.children[static_cast<std::size_t>(k.child)].id);
      type += ", see [" + h + "](#" + Anchor(h) + ")";
    }
    out += "| `" + k.key + "` | " + Cell(type) + " | " +
           Cell(k.required ? "required" : k.default_value) + " | " + Cell(k.range) + " | " +
           Cell(k.unit) + " | " + Cell(k.doc) + " |\n";
  }
  for (const SectionDoc& c : s.children) Print(c, headings, printed, out);
}

void CollectPaths(const SectionDoc& s, std::vector<std::string>& out) {
  for (const KeyDoc& k : s.keys) out.push_back(Join(s.path, k.key));
  for (const SectionDoc& c : s.children) CollectPaths(c, out);
}

}  // namespace

std::string Markdown(const SectionDoc& root, const std::string& preamble) {
  std::map<const void*, std::string> headings;
  AssignHeadings(root, headings);
  std::set<const void*> printed;
  std::string out = preamble;
  Print(root, headings, printed, out);
  return out;
}

std::vector<std::string> KeyPaths(const SectionDoc& root) {
  std::vector<std::string> out;
  CollectPaths(root, out);
  return out;
}

}  // namespace shoal::schema
