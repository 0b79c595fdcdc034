#include "scenario/scenario.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "control/leadership.hpp"

// Loading is done in two passes over one tree:
//   1. Parse: walk the YAML tree, reject unknown/duplicate keys and values of
//      the wrong type or shape, and fill the Scenario. Every field read is
//      recorded with its source line under its field path.
//   2. Validate: check ranges and cross-field rules on the filled Scenario,
//      reporting each failure at the line recorded for its field path (or for
//      the nearest enclosing field when the value is a default).
//
// Messages read "<origin>:<line>: <field path>: <what is wrong>". Lines are
// 1-based. Field paths join mapping keys with '.' and index lists from 0:
// `vehicles[2].initial[1]` is the y of the third vehicle's initial pose, and
// `graph.senses.3[0]` the first id that vehicle 3 senses.

namespace shoal {
namespace {

using YAML::Node;

constexpr std::string_view kModelBlueRov1 = "bluerov1-3dof";
constexpr std::string_view kModelBlueRov2 = "bluerov2-heavy-6dof";
/// Depths a scenario may ask for: the surface down to the BlueROV2's rated 100 m.
constexpr double kMaxDepthM = 100.0;

// ---------------------------------------------------------------- formatting

std::string FormatNumber(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

template <int N>
std::string FormatVector(const Eigen::Matrix<double, N, 1>& v) {
  std::string out = "[";
  for (int k = 0; k < N; ++k) out += (k ? ", " : "") + FormatNumber(v[k]);
  return out + "]";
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

// --------------------------------------------------------------------- paths

std::string Join(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string Index(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

/// "vehicles[2].initial" -> "vehicles[2]" -> "vehicles" -> "".
std::string Parent(const std::string& path) {
  const auto cut = path.find_last_of(".[");
  return cut == std::string::npos ? std::string() : path.substr(0, cut);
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

// -------------------------------------------------------------------- reader

/// Reads typed values out of YAML nodes and throws ScenarioError with the
/// origin, line and field path. Remembers the line of every field it visits so
/// that later checks can point at it.
class Reader {
 public:
  using Handler = std::function<void(const Node&, const std::string&)>;
  struct Field {
    std::string_view key;
    Handler read;
  };

  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void FailLine(int line, const std::string& path, const std::string& what) const {
    std::string msg = origin_ + ":" + std::to_string(line > 0 ? line : 1) + ": ";
    if (!path.empty()) msg += path + ": ";
    throw ScenarioError(msg + what);
  }

  /// Fails at the line recorded for `path`, or for its nearest recorded parent.
  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    FailLine(LineFor(path), path, what);
  }

  void Record(const std::string& path, int line) {
    if (line > 0) lines_.emplace(path, line);
  }
  bool Has(const std::string& path) const { return lines_.count(path) != 0; }

  int LineFor(std::string path) const {
    for (;;) {
      const auto it = lines_.find(path);
      if (it != lines_.end()) return it->second;
      if (path.empty()) return 1;
      path = Parent(path);
    }
  }

  double Number(const Node& n, const std::string& path) const {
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

  long long Integer(const Node& n, const std::string& path) const {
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

  int Int(const Node& n, const std::string& path) const {
    const long long x = Integer(n, path);
    if (x < INT_MIN || x > INT_MAX) Fail(path, "integer out of range: " + n.Scalar());
    return static_cast<int>(x);
  }

  std::uint64_t Unsigned(const Node& n, const std::string& path) const {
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

  bool Bool(const Node& n, const std::string& path) const {
    if (n.IsScalar() && n.Tag() == "?") {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    Fail(path, "expected true or false, got " + Describe(n));
  }

  std::string String(const Node& n, const std::string& path) const {
    if (!n.IsScalar()) Fail(path, "expected a string, got " + Describe(n));
    return n.Scalar();
  }

  /// Index into `choices` of the string at n.
  std::size_t Choice(const Node& n, const std::string& path,
                     std::initializer_list<std::string_view> choices) const {
    const std::string s = String(n, path);
    std::size_t k = 0;
    std::string names;
    for (std::string_view c : choices) {
      if (s == c) return k;
      names += (k++ ? " | " : "") + std::string(c);
    }
    Fail(path, "expected one of " + names + ", got " + Quote(s));
  }

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const Node& n, const std::string& path) {
    const std::string shape = "expected a list of " + std::to_string(N) + " numbers, got ";
    if (!n.IsSequence()) Fail(path, shape + Describe(n));
    if (n.size() != static_cast<std::size_t>(N)) {
      Fail(path, shape + std::to_string(n.size()) + (n.size() == 1 ? " number" : " numbers"));
    }
    Eigen::Matrix<double, N, 1> v;
    for (int k = 0; k < N; ++k) {
      const Node e = n[static_cast<std::size_t>(k)];
      const std::string p = Index(path, static_cast<std::size_t>(k));
      Record(p, LineOf(e));
      v[k] = Number(e, p);
    }
    return v;
  }

  /// A list of N numbers, or one number standing for all N.
  template <int N>
  Eigen::Matrix<double, N, 1> VectorOrNumber(const Node& n, const std::string& path) {
    if (n.IsScalar()) return Eigen::Matrix<double, N, 1>::Constant(Number(n, path));
    return Vector<N>(n, path);
  }

  /// Visits each element of a list; `each(element, path, index)`.
  void List(const Node& n, const std::string& path,
            const std::function<void(const Node&, const std::string&, std::size_t)>& each) {
    if (!n.IsSequence()) Fail(path, "expected a list, got " + Describe(n));
    std::size_t k = 0;
    for (const Node& e : n) {
      const std::string p = Index(path, k);
      Record(p, LineOf(e));
      each(e, p, k++);
    }
  }

  std::vector<int> IntList(const Node& n, const std::string& path) {
    std::vector<int> out;
    List(n, path,
         [&](const Node& e, const std::string& p, std::size_t) { out.push_back(Int(e, p)); });
    return out;
  }

  /// Visits each entry of a mapping, rejecting non-scalar and duplicate keys;
  /// `each(key, value, path)` with path = parent.key (recorded at the key's line).
  void Entries(const Node& n, const std::string& path,
               const std::function<void(const Node&, const Node&, const std::string&)>& each) {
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

  /// Reads a mapping with a fixed set of keys; an unknown key is an error.
  void Map(const Node& n, const std::string& path, const std::vector<Field>& fields) {
    Entries(n, path, [&](const Node& key, const Node& value, const std::string& child) {
      const auto f = std::find_if(fields.begin(), fields.end(),
                                  [&](const Field& field) { return field.key == key.Scalar(); });
      if (f == fields.end()) {
        std::string known;
        for (const Field& field : fields)
          known += (known.empty() ? "" : ", ") + std::string(field.key);
        Fail(child, "unknown key " + Quote(key.Scalar()) + " (known keys: " + known + ")");
      }
      f->read(value, child);
    });
  }

  void Require(const std::string& parent, std::string_view key) const {
    const std::string path = Join(parent, key);
    if (!Has(path)) Fail(path, "required key '" + std::string(key) + "' is missing");
  }

  // Handlers that store a value straight into a field.
  Handler Into(double& out) {
    return [this, &out](const Node& n, const std::string& p) { out = Number(n, p); };
  }
  Handler Into(int& out) {
    return [this, &out](const Node& n, const std::string& p) { out = Int(n, p); };
  }
  Handler Into(bool& out) {
    return [this, &out](const Node& n, const std::string& p) { out = Bool(n, p); };
  }
  Handler Into(std::string& out) {
    return [this, &out](const Node& n, const std::string& p) { out = String(n, p); };
  }
  template <int N>
  Handler Into(Eigen::Matrix<double, N, 1>& out) {
    return [this, &out](const Node& n, const std::string& p) { out = Vector<N>(n, p); };
  }

 private:
  std::string origin_;
  std::map<std::string, int> lines_;  // field path -> 1-based line
};

// --------------------------------------------------------------------- parse

void ParseVehicle(Reader& r, const Node& n, const std::string& path, VehicleSpec& v) {
  r.Map(n, path,
        {{"id", r.Into(v.id)},
         {"leader", r.Into(v.leader)},
         {"initial", r.Into(v.initial)},
         {"initial_nu", r.Into(v.initial_nu)},
         {"initial_depth", r.Into(v.initial_depth)},
         {"offset",  // [x, y], or [x, y, z] with the depth offset (6-DOF)
          [&](const Node& o, const std::string& p) {
            if (o.IsSequence() && o.size() == 3) {
              const Vector3d xyz = r.Vector<3>(o, p);
              v.offset = xyz.head<2>();
              v.depth_offset = xyz.z();
            } else {
              v.offset = r.Vector<2>(o, p);
            }
          }}});
  r.Require(path, "id");
}

void ParseShape(Reader& r, const Node& n, const std::string& path, ShapeSpec& s) {
  double angle = s.wedge_angle_deg, heading = std::nan("");
  r.Map(n, path,
        {{"kind",
          [&](const Node& v, const std::string& p) {
            // The order of ShapeKind, then "v" for the wedge.
            const std::size_t k = r.Choice(
                v, p, {"line_abreast", "column", "wedge", "diamond", "circle", "grid", "v"});
            s.kind = k == 6 ? ShapeKind::kWedge : static_cast<ShapeKind>(k);
          }},
         {"spacing", r.Into(s.spacing_m)},
         {"angle_deg", r.Into(angle)},
         {"columns", r.Into(s.columns)},
         {"heading_deg", r.Into(heading)}});
  r.Require(path, "kind");
  s.wedge_angle_deg = angle;
  // NaN: not given; the loader then points the shape along the first leg.
  s.heading_rad = heading * std::numbers::pi / 180.0;
}

void ParseFormation(Reader& r, const Node& n, const std::string& path, Scenario& s) {
  FormationShapeSpec& fs = s.formation_shape;
  r.Map(n, path,
        {{"scale_rate", r.Into(s.formation.scale_rate)},
         {"passage_lookahead", r.Into(s.formation.passage_lookahead)},
         {"passage_exit_margin", r.Into(s.formation.passage_exit_margin)},
         {"passage_memory_s", r.Into(s.formation.passage_memory_s)},
         {"passage_fit",
          [&](const Node& v, const std::string& p) {
            s.formation.passage_fit = r.Choice(v, p, {"pairwise", "lateral"}) == 0
                                          ? FormationParams::PassageFit::kPairwise
                                          : FormationParams::PassageFit::kLateral;
          }},
         {"shape",
          [&](const Node& v, const std::string& p) {
            fs.has_shape = true;
            ParseShape(r, v, p, fs.shape);
          }},
         {"changes", [&](const Node& v, const std::string& p) {
            fs.changes.clear();
            r.List(v, p, [&](const Node& e, const std::string& ep, std::size_t) {
              FormationChangeSpec& c = fs.changes.emplace_back();
              r.Map(e, ep,
                    {{"at_s", r.Into(c.at_s)},
                     {"duration_s", r.Into(c.duration_s)},
                     {"shape",
                      [&](const Node& x, const std::string& q) { ParseShape(r, x, q, c.shape); }}});
              r.Require(ep, "at_s");
              r.Require(ep, "shape");
            });
          }}});
}

void ParseGraph(Reader& r, const Node& n, const std::string& path, GraphSpec& g) {
  r.Map(n, path,
        {{"reference", [&](const Node& v, const std::string& p) { g.reference = r.IntList(v, p); }},
         {"senses", [&](const Node& v, const std::string& p) {
            r.Entries(v, p, [&](const Node& key, const Node& list, const std::string& child) {
              const int id = r.Int(key, child);
              if (g.senses.count(id))
                r.Fail(child, "vehicle " + std::to_string(id) + " is listed twice");
              g.senses[id] = r.IntList(list, child);
            });
          }}});
}

void ParseReference(Reader& r, const Node& n, const std::string& path, ReferenceSpec& ref) {
  r.Map(n, path,
        {{"waypoints",
          [&](const Node& v, const std::string& p) {
            ref.waypoints.clear();
            r.List(v, p, [&](const Node& e, const std::string& ep, std::size_t) {
              ref.waypoints.push_back(r.Vector<2>(e, ep));
            });
          }},
         {"speed_mps", r.Into(ref.speed_mps)},
         {"corner_radius_m", r.Into(ref.corner_radius_m)},
         {"depth_m", r.Into(ref.depth.initial_m)},
         {"depth_changes", [&](const Node& v, const std::string& p) {
            ref.depth.changes.clear();
            r.List(v, p, [&](const Node& e, const std::string& ep, std::size_t) {
              DepthChange& c = ref.depth.changes.emplace_back();
              r.Map(e, ep,
                    {{"at_s", r.Into(c.at_s)},
                     {"to_m", r.Into(c.to_m)},
                     {"duration_s", r.Into(c.duration_s)}});
              r.Require(ep, "at_s");
              r.Require(ep, "to_m");
            });
          }}});
}

void ParseController(Reader& r, const Node& n, const std::string& path, ControllerParams& c) {
  r.Map(n, path,
        {{"q_diag", r.Into(c.q_diag)},
         {"neurons", r.Into(c.basis.neurons)},
         {"basis",
          [&](const Node& v, const std::string& p) {
            c.basis.kind = r.Choice(v, p, {"gaussian", "log-sigmoid"}) == 0
                               ? BasisKind::kGaussian
                               : BasisKind::kLogSigmoid;
          }},
         {"width", r.Into(c.basis.width)},
         {"kappa", r.Into(c.basis.kappa)},
         {"input_scale", r.Into(c.basis.input_scale)},
         {"gamma_c", r.Into(c.gamma_c)},
         {"c0", r.Into(c.c0)},
         {"c_min", r.Into(c.c_min)},
         {"c_max", r.Into(c.c_max)},
         {"gamma_w", r.Into(c.gamma_w)},
         {"w_bound",  // per output axis (surge, sway, yaw), or one number for all
          [&](const Node& v, const std::string& p) { c.w_bound = r.VectorOrNumber<3>(v, p); }},
         {"w_epsilon", r.Into(c.w_epsilon)},
         {"gamma_s", r.Into(c.gamma_s)},
         {"s_max", r.Into(c.s_max)},
         {"robust_floor", r.Into(c.robust_floor)},
         {"heave_q", r.Into(c.heave_q)}});
}

void ParseSensors(Reader& r, const Node& n, const std::string& path, SensorSpec& s) {
  r.Map(n, path,
        {{"camera",
          [&](const Node& v, const std::string& p) {
            r.Map(v, p,
                  {{"range_m", r.Into(s.camera.range_m)},
                   {"fov_deg", r.Into(s.camera.fov_deg)},
                   {"noise_pos_m", r.Into(s.camera.noise_pos_m)},
                   {"noise_psi_rad", r.Into(s.camera.noise_psi_rad)},
                   {"noise_vel_mps", r.Into(s.camera.noise_vel_mps)}});
          }},
         {"sonar_range_m", r.Into(s.sonar_range_m)},
         {"passage_range_m", r.Into(s.passage_range_m)}});
}

/// The keys every link has (channel.camera, .own_state, .acoustic).
std::vector<Reader::Field> LinkFields(Reader& r, channel::LinkSpec& l) {
  return {{"loss", r.Into(l.loss.rate)},
          {"burst_length", r.Into(l.loss.burst_length)},
          {"delay_s", r.Into(l.delay_s)},
          {"jitter_s", r.Into(l.jitter_s)},
          {"reorder", r.Into(l.reorder)}};
}

void ParseChannel(Reader& r, const Node& n, const std::string& path, ChannelSpec& c) {
  r.Map(n, path,
        {{"camera",
          [&](const Node& v, const std::string& p) { r.Map(v, p, LinkFields(r, c.camera)); }},
         {"own_state",
          [&](const Node& v, const std::string& p) {
            auto fields = LinkFields(r, c.own_state);
            fields.push_back({"rate_hz", r.Into(c.own_state.rate_hz)});
            r.Map(v, p, fields);
          }},
         {"acoustic", [&](const Node& v, const std::string& p) {
            auto fields = LinkFields(r, c.acoustic.link);
            fields.push_back({"sound_speed_mps", r.Into(c.acoustic.sound_speed_mps)});
            fields.push_back({"bit_rate_bps", r.Into(c.acoustic.bit_rate_bps)});
            fields.push_back({"message_bytes", r.Into(c.acoustic.message_bytes)});
            fields.push_back({"range_m", r.Into(c.acoustic.range_m)});
            r.Map(v, p, fields);
          }}});
}

void ParseRoot(Reader& r, const Node& root, Scenario& s) {
  r.Record("", LineOf(root));
  r.Map(
      root, "",
      {{"name", r.Into(s.name)},
       {"seed", [&](const Node& v, const std::string& p) { s.seed = r.Unsigned(v, p); }},
       {"duration_s", r.Into(s.duration_s)},
       {"clock",
        [&](const Node& v, const std::string& p) {
          s.clock = r.Choice(v, p, {"lockstep", "realtime"}) == 0 ? ClockMode::kLockstep
                                                                  : ClockMode::kRealtime;
        }},
       {"rates",
        [&](const Node& v, const std::string& p) {
          r.Map(v, p,
                {{"control_hz", r.Into(s.rates.control_hz)},
                 {"camera_hz", r.Into(s.rates.camera_hz)},
                 {"integration_step_s", r.Into(s.rates.integration_step_s)},
                 {"acoustic_hz", r.Into(s.rates.acoustic_hz)}});
        }},
       {"model", r.Into(s.model)},
       {"vehicle",
        [&](const Node& v, const std::string& p) {
          r.Map(v, p,
                {{"mass", r.Into(s.vehicle.mass_diag)},
                 {"damping", r.Into(s.vehicle.damping_diag)},
                 {"tau_max", r.Into(s.vehicle.tau_max)}});
        }},
       {"vehicles",
        [&](const Node& v, const std::string& p) {
          s.vehicles.clear();
          r.List(v, p, [&](const Node& e, const std::string& ep, std::size_t) {
            ParseVehicle(r, e, ep, s.vehicles.emplace_back());
          });
        }},
       {"attitude",
        [&](const Node& v, const std::string& p) {
          r.Map(v, p,
                {{"hold_level", r.Into(s.attitude.hold_level)},
                 {"k_angle", r.Into(s.attitude.k_angle)},
                 {"k_rate", r.Into(s.attitude.k_rate)}});
        }},
       {"graph", [&](const Node& v, const std::string& p) { ParseGraph(r, v, p, s.graph); }},
       {"reference",
        [&](const Node& v, const std::string& p) { ParseReference(r, v, p, s.reference); }},
       {"controller",
        [&](const Node& v, const std::string& p) { ParseController(r, v, p, s.controller); }},
       {"collision_avoidance",
        [&](const Node& v, const std::string& p) {
          CollisionAvoidanceParams& ca = s.collision_avoidance;
          r.Map(v, p,
                {{"enabled", r.Into(ca.enabled)},
                 {"d_in", r.Into(ca.d_in)},
                 {"d_out", r.Into(ca.d_out)},
                 {"sigma", r.Into(ca.sigma)},
                 {"gain", r.Into(ca.gain)}});
        }},
       {"obstacles",
        [&](const Node& v, const std::string& p) {
          s.obstacles.clear();
          r.List(v, p, [&](const Node& e, const std::string& ep, std::size_t) {
            ObstacleSpec& o = s.obstacles.emplace_back();
            r.Map(e, ep,
                  {{"center", r.Into(o.center)},
                   {"radius", r.Into(o.radius)},
                   {"velocity", r.Into(o.velocity)}});
            r.Require(ep, "center");
          });
        }},
       {"obstacle_avoidance",
        [&](const Node& v, const std::string& p) {
          ObstacleAvoidanceParams& oa = s.obstacle_avoidance;
          r.Map(v, p,
                {{"enabled", r.Into(oa.enabled)},
                 {"r_in", r.Into(oa.r_in)},
                 {"clearance", r.Into(oa.clearance)},
                 {"ramp_length", r.Into(oa.ramp_length)},
                 {"max_shift", r.Into(oa.max_shift)}});
        }},
       {"obstacle_repulsion",
        [&](const Node& v, const std::string& p) {
          ObstacleRepulsionParams& orp = s.obstacle_repulsion;
          r.Map(v, p,
                {{"enabled", r.Into(orp.enabled)},
                 {"clearance", r.Into(orp.clearance)},
                 {"band", r.Into(orp.band)},
                 {"gain", r.Into(orp.gain)},
                 {"damping", r.Into(orp.damping)}});
        }},
       {"passages",
        [&](const Node& v, const std::string& p) {
          s.passages.clear();
          r.List(v, p, [&](const Node& e, const std::string& ep, std::size_t) {
            PassageSpec& ps = s.passages.emplace_back();
            r.Map(e, ep,
                  {{"start", r.Into(ps.start)},
                   {"end", r.Into(ps.end)},
                   {"width", r.Into(ps.width)},
                   {"delta", r.Into(ps.delta)}});
            r.Require(ep, "start");
            r.Require(ep, "end");
          });
        }},
       {"formation", [&](const Node& v, const std::string& p) { ParseFormation(r, v, p, s); }},
       {"disturbance",
        [&](const Node& v, const std::string& p) {
          r.Map(v, p,
                {{"paper_eq33", r.Into(s.disturbance.paper_eq33)},
                 {"current", r.Into(s.disturbance.current)}});
        }},
       {"sensors", [&](const Node& v, const std::string& p) { ParseSensors(r, v, p, s.sensors); }},
       {"channel", [&](const Node& v, const std::string& p) { ParseChannel(r, v, p, s.channel); }},
       {"onboard",
        [&](const Node& v, const std::string& p) {
          r.Map(v, p,
                {{"neighbour_prediction",
                  [&](const Node& x, const std::string& q) {
                    s.onboard.neighbour_prediction =
                        r.Choice(x, q, {"constant_velocity", "hold"}) == 0
                            ? NeighbourPrediction::kConstantVelocity
                            : NeighbourPrediction::kHold;
                  }},
                 {"own_state_prediction",
                  [&](const Node& x, const std::string& q) {
                    s.onboard.predict_own_state = r.Choice(x, q, {"model", "none"}) == 0;
                  }},
                 {"max_observation_age_s", r.Into(s.onboard.max_observation_age_s)}});
        }},
       {"faults", [&](const Node& v, const std::string& p) {
          FaultSpec& f = s.faults;
          r.Map(v, p,
                {{"stale_after_periods", r.Into(f.stale_after_periods)},
                 {"leader_successors",
                  [&](const Node& x, const std::string& q) {
                    f.leader_successors = r.IntList(x, q);
                  }},
                 {"on_supervisor_loss",
                  [&](const Node& x, const std::string& q) {
                    f.on_supervisor_loss = r.Choice(x, q, {"continue", "hold"}) == 0
                                               ? FaultSpec::SupervisorLoss::kContinue
                                               : FaultSpec::SupervisorLoss::kHold;
                  }},
                 {"rearm", r.Into(f.rearm)},
                 {"rearm_fresh_s", r.Into(f.rearm_fresh_s)}});
        }}});
  r.Require("", "name");
  r.Require("", "vehicles");

  // The disturbance section drives the plant's eq. 33 terms and current.
  s.vehicle.unmodelled_dynamics = s.disturbance.paper_eq33;
  s.vehicle.disturbance = s.disturbance.paper_eq33;
  s.vehicle.current_ned = s.disturbance.current;
  s.vehicle6.current_ned = Vector3d(s.disturbance.current.x(), s.disturbance.current.y(), 0.0);
}

// ------------------------------------------------------------------ validate

/// Range and cross-field checks, run once the whole file has been read.
class Checker {
 public:
  explicit Checker(const Reader& r) : r_(r) {}

  void Positive(double v, const std::string& path) const {
    if (!(v > 0.0)) r_.Fail(path, "must be > 0, got " + FormatNumber(v));
  }
  void NonNegative(double v, const std::string& path) const {
    if (!(v >= 0.0)) r_.Fail(path, "must be >= 0, got " + FormatNumber(v));
  }
  /// lo <= v <= hi, or lo < v when open_lo, v < hi when open_hi.
  void InRange(double v, const std::string& path, double lo, double hi, bool open_lo = false,
               bool open_hi = false) const {
    const bool ok = (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
    if (!ok) {
      r_.Fail(path, "must be in " + std::string(open_lo ? "(" : "[") + FormatNumber(lo) + ", " +
                        FormatNumber(hi) + (open_hi ? ")" : "]") + ", got " + FormatNumber(v));
    }
  }
  template <int N>
  void Positive(const Eigen::Matrix<double, N, 1>& v, const std::string& path) const {
    for (int k = 0; k < N; ++k) Positive(v[k], Index(path, static_cast<std::size_t>(k)));
  }
  template <int N>
  void NonNegative(const Eigen::Matrix<double, N, 1>& v, const std::string& path) const {
    for (int k = 0; k < N; ++k) NonNegative(v[k], Index(path, static_cast<std::size_t>(k)));
  }
  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    r_.Fail(path, what);
  }

 private:
  const Reader& r_;
};

void ValidateRates(const Checker& c, const Scenario& s) {
  const RatesSpec& rt = s.rates;
  c.Positive(rt.control_hz, "rates.control_hz");
  c.Positive(rt.camera_hz, "rates.camera_hz");
  c.Positive(rt.integration_step_s, "rates.integration_step_s");
  c.Positive(rt.acoustic_hz, "rates.acoustic_hz");
  if (rt.camera_hz > rt.control_hz) {
    c.Fail("rates.camera_hz", FormatNumber(rt.camera_hz) + " Hz exceeds control_hz " +
                                  FormatNumber(rt.control_hz) + " Hz");
  }
  // The plant advances a whole number of RK4 steps per control period.
  const double period = 1.0 / rt.control_hz;
  const double ratio = period / rt.integration_step_s;
  const double n = std::round(ratio);
  if (n < 1.0 || std::abs(n * rt.integration_step_s - period) > 1e-9 * period) {
    c.Fail("rates.integration_step_s",
           FormatNumber(rt.integration_step_s) + " s does not divide the control period " +
               FormatNumber(period) + " s (ratio " + FormatNumber(ratio) + ")");
  }
}

void ValidateVehicles(const Checker& c, const Reader& r, const Scenario& s) {
  if (s.vehicles.empty()) c.Fail("vehicles", "the list is empty; at least one vehicle is needed");
  std::map<int, std::size_t> index_of;
  int leaders = 0;
  std::size_t first_leader = 0;
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const VehicleSpec& v = s.vehicles[k];
    const std::string p = Index("vehicles", k);
    if (v.id < 1) c.Fail(p + ".id", "must be >= 1, got " + std::to_string(v.id));
    const auto [it, fresh] = index_of.emplace(v.id, k);
    if (!fresh) {
      const std::string first = Index("vehicles", it->second);
      c.Fail(p + ".id", "duplicate id " + std::to_string(v.id) + " (also " + first + ", line " +
                            std::to_string(r.LineFor(first)) + ")");
    }
    if (v.leader) {
      if (leaders == 0) first_leader = k;
      if (++leaders > 1) {
        c.Fail(p + ".leader", "more than one leader: vehicles " +
                                  std::to_string(s.vehicles[first_leader].id) + " and " +
                                  std::to_string(v.id) + "; exactly one must have leader: true");
      }
    }
  }
  if (leaders == 0) c.Fail("vehicles", "no vehicle has leader: true; exactly one must");
}

void ValidateGraph(const Checker& c, const Scenario& s) {
  std::set<int> ids;
  for (const VehicleSpec& v : s.vehicles) ids.insert(v.id);
  const int leader = s.LeaderId();

  for (std::size_t k = 0; k < s.graph.reference.size(); ++k) {
    const int id = s.graph.reference[k];
    if (!ids.count(id)) {
      c.Fail(Index("graph.reference", k), "unknown vehicle id " + std::to_string(id));
    }
  }
  if (s.graph.reference != std::vector<int>{leader}) {
    c.Fail("graph.reference", "must be exactly [" + std::to_string(leader) +
                                  "] (the leader; only it senses the reference), got " +
                                  FormatIds(s.graph.reference));
  }

  for (const auto& [i, js] : s.graph.senses) {
    const std::string p = "graph.senses." + std::to_string(i);
    if (!ids.count(i)) c.Fail(p, "unknown vehicle id " + std::to_string(i));
    std::set<int> seen;
    for (std::size_t k = 0; k < js.size(); ++k) {
      const std::string pk = Index(p, k);
      if (!ids.count(js[k])) c.Fail(pk, "unknown vehicle id " + std::to_string(js[k]));
      if (js[k] == i) c.Fail(pk, "vehicle " + std::to_string(i) + " cannot sense itself");
      if (!seen.insert(js[k]).second)
        c.Fail(pk, "vehicle " + std::to_string(js[k]) + " listed twice");
    }
  }

  // Information flows j -> i when i senses j. A vehicle reaches the reference
  // if it senses it directly or senses a vehicle that does (fixed point).
  std::set<int> reached(s.graph.reference.begin(), s.graph.reference.end());
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [i, js] : s.graph.senses) {
      if (reached.count(i)) continue;
      if (std::any_of(js.begin(), js.end(), [&](int j) { return reached.count(j) != 0; })) {
        reached.insert(i);
        grew = true;
      }
    }
  }
  std::vector<int> cut_off;
  for (const VehicleSpec& v : s.vehicles) {
    if (!reached.count(v.id)) cut_off.push_back(v.id);
  }
  if (!cut_off.empty()) {
    const bool one = cut_off.size() == 1;
    // What each of them senses (none reaches the reference), and the missing
    // link: the cut-off vehicle and reached vehicle whose offsets are nearest.
    std::string senses;
    for (int i : cut_off) {
      senses += (senses.empty() ? "" : ", ") + std::to_string(i) + ": " + FormatIds(s.Senses(i));
    }
    int from = cut_off.front(), to = s.graph.reference.front();
    double best = std::numeric_limits<double>::infinity();
    for (int i : cut_off) {
      for (int j : reached) {
        const double d = (s.Vehicle(i).offset - s.Vehicle(j).offset).norm();
        if (d < best) {
          best = d;
          from = i;
          to = j;
        }
      }
    }
    std::vector<int> fixed = s.Senses(from);
    fixed.push_back(to);
    c.Fail("graph", std::string(one ? "vehicle " : "vehicles ") + FormatIds(cut_off) +
                        " cannot reach the reference: no chain of graph.senses leads from " +
                        (one ? "it" : "them") + " to a vehicle in graph.reference " +
                        FormatIds(s.graph.reference) +
                        " (i senses j carries j's information to i); " +
                        (one ? "it senses " : "they sense ") + senses +
                        "; the missing link: e.g. graph.senses." + std::to_string(from) + ": " +
                        FormatIds(fixed) + " (" + std::to_string(to) +
                        ", which reaches the reference, has the nearest slot)");
  }
}

void ValidateFaults(const Checker& c, const Scenario& s) {
  const FaultSpec& f = s.faults;
  c.InRange(f.stale_after_periods, "faults.stale_after_periods", 1.0, 1000.0);
  c.InRange(f.rearm_fresh_s, "faults.rearm_fresh_s", 0.0, 60.0);
  std::set<int> ids, seen;
  for (const VehicleSpec& v : s.vehicles) ids.insert(v.id);
  const int leader = s.LeaderId();
  for (std::size_t k = 0; k < f.leader_successors.size(); ++k) {
    const int id = f.leader_successors[k];
    const std::string pk = Index("faults.leader_successors", k);
    if (!ids.count(id)) c.Fail(pk, "unknown vehicle id " + std::to_string(id));
    if (id == leader) c.Fail(pk, "vehicle " + std::to_string(id) + " is the leader itself");
    if (!seen.insert(id).second) c.Fail(pk, "vehicle " + std::to_string(id) + " listed twice");
  }
}

void ValidateReference(const Checker& c, const ReferenceSpec& ref) {
  if (ref.waypoints.size() < 2) {
    c.Fail("reference.waypoints",
           "needs at least 2 waypoints, got " + std::to_string(ref.waypoints.size()));
  }
  for (std::size_t k = 1; k < ref.waypoints.size(); ++k) {
    if ((ref.waypoints[k] - ref.waypoints[k - 1]).norm() < 1e-9) {
      c.Fail(Index("reference.waypoints", k),
             FormatVector(ref.waypoints[k]) + " repeats the previous waypoint");
    }
  }
  c.Positive(ref.speed_mps, "reference.speed_mps");
  c.NonNegative(ref.corner_radius_m, "reference.corner_radius_m");
}

void ValidateController(const Checker& c, const ControllerParams& p) {
  c.Positive(p.q_diag, "controller.q_diag");
  if (p.basis.neurons < 1 || p.basis.neurons > kMaxNeurons) {
    c.Fail("controller.neurons", "must be in [1, " + std::to_string(kMaxNeurons) + "], got " +
                                     std::to_string(p.basis.neurons));
  }
  c.Positive(p.basis.width, "controller.width");
  c.Positive(p.basis.kappa, "controller.kappa");
  c.Positive(p.basis.input_scale, "controller.input_scale");
  c.NonNegative(p.gamma_c, "controller.gamma_c");
  c.Positive(p.c_min, "controller.c_min");
  if (p.c_min > p.c_max) {
    c.Fail("controller.c_min", FormatNumber(p.c_min) + " exceeds c_max " + FormatNumber(p.c_max));
  }
  c.InRange(p.c0, "controller.c0", p.c_min, p.c_max);
  c.NonNegative(p.gamma_w, "controller.gamma_w");
  c.Positive(p.w_bound, "controller.w_bound");
  // ε_θ of the projection operator (eq. 21) is a fraction of the bound.
  c.InRange(p.w_epsilon, "controller.w_epsilon", 0.0, 1.0, /*open_lo=*/true);
  c.NonNegative(p.gamma_s, "controller.gamma_s");
  c.NonNegative(p.s_max, "controller.s_max");
  // Floor on e^{−t} ∈ (0, 1] (eq. 23).
  c.InRange(p.robust_floor, "controller.robust_floor", 0.0, 1.0, /*open_lo=*/true);
}

void ValidateGeometry(const Checker& c, const Scenario& s) {
  const CollisionAvoidanceParams& ca = s.collision_avoidance;
  c.Positive(ca.d_in, "collision_avoidance.d_in");
  if (ca.d_in >= ca.d_out) {
    c.Fail("collision_avoidance.d_in", "must be less than d_out, got d_in " +
                                           FormatNumber(ca.d_in) + " >= d_out " +
                                           FormatNumber(ca.d_out));
  }
  c.Positive(ca.sigma, "collision_avoidance.sigma");
  c.NonNegative(ca.gain, "collision_avoidance.gain");

  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    c.Positive(s.obstacles[k].radius, Index("obstacles", k) + ".radius");
    // Faster than the vehicles' top speed (about 1.5 m/s) nothing can avoid it.
    if (s.obstacles[k].velocity.norm() > 1.5) {
      c.Fail(Index("obstacles", k) + ".velocity",
             "speed " + FormatNumber(s.obstacles[k].velocity.norm()) +
                 " m/s exceeds 1.5 m/s, about the vehicles' top speed");
    }
  }
  const ObstacleAvoidanceParams& oa = s.obstacle_avoidance;
  c.Positive(oa.r_in, "obstacle_avoidance.r_in");
  c.NonNegative(oa.clearance, "obstacle_avoidance.clearance");
  c.Positive(oa.ramp_length, "obstacle_avoidance.ramp_length");
  c.InRange(oa.max_shift, "obstacle_avoidance.max_shift", 0.0, 30.0, /*open_lo=*/true);
  const ObstacleRepulsionParams& orp = s.obstacle_repulsion;
  c.NonNegative(orp.clearance, "obstacle_repulsion.clearance");
  c.Positive(orp.band, "obstacle_repulsion.band");
  c.NonNegative(orp.gain, "obstacle_repulsion.gain");
  c.NonNegative(orp.damping, "obstacle_repulsion.damping");

  for (std::size_t k = 0; k < s.passages.size(); ++k) {
    const PassageSpec& ps = s.passages[k];
    const std::string p = Index("passages", k);
    if ((ps.end - ps.start).norm() < 1e-9) {
      c.Fail(p + ".end", FormatVector(ps.end) + " coincides with start " + FormatVector(ps.start));
    }
    c.Positive(ps.width, p + ".width");
    c.NonNegative(ps.delta, p + ".delta");
    if (ps.width <= ps.delta) {
      c.Fail(p + ".width", "must exceed delta, got width " + FormatNumber(ps.width) + " <= delta " +
                               FormatNumber(ps.delta));
    }
  }
  c.Positive(s.formation.scale_rate, "formation.scale_rate");
  c.NonNegative(s.formation.passage_lookahead, "formation.passage_lookahead");
  c.NonNegative(s.formation.passage_memory_s, "formation.passage_memory_s");
  c.NonNegative(s.formation.passage_exit_margin, "formation.passage_exit_margin");
}

void ValidateSensors(const Checker& c, const SensorSpec& s) {
  c.Positive(s.camera.range_m, "sensors.camera.range_m");
  c.InRange(s.camera.fov_deg, "sensors.camera.fov_deg", 0.0, 360.0, /*open_lo=*/true);
  c.NonNegative(s.camera.noise_pos_m, "sensors.camera.noise_pos_m");
  c.NonNegative(s.camera.noise_psi_rad, "sensors.camera.noise_psi_rad");
  c.NonNegative(s.camera.noise_vel_mps, "sensors.camera.noise_vel_mps");
  c.Positive(s.sonar_range_m, "sensors.sonar_range_m");
  c.Positive(s.passage_range_m, "sensors.passage_range_m");
}

/// Runs params.Validate() and turns its std::invalid_argument into a
/// ScenarioError at `section`.
template <typename Params>
void CheckOwnRules(const Checker& c, const std::string& section, const Params& params) {
  try {
    params.Validate();
  } catch (const std::invalid_argument& e) {
    c.Fail(section, e.what());
  }
}

void ValidateChannel(const Checker& c, const Scenario& s) {
  // The channel's own rules; its messages already name the field
  // (channel.camera.loss: ...), reported at the field's line when it has one.
  auto check = [&c](const std::string& section, auto&& validate) {
    try {
      validate(section);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      const auto colon = what.find(':');
      const std::string field = colon == std::string::npos ? section : what.substr(0, colon);
      c.Fail(field, what.substr(colon == std::string::npos ? 0 : colon + 2));
    }
  };
  check("channel.camera", [&](const std::string& w) { s.channel.camera.Validate(w); });
  check("channel.own_state", [&](const std::string& w) { s.channel.own_state.Validate(w); });
  check("channel.acoustic", [&](const std::string& w) { s.channel.acoustic.Validate(w); });
  if (s.channel.camera.rate_hz != 0.0) c.Fail("channel.camera", "its rate is rates.camera_hz");
  c.Positive(s.onboard.max_observation_age_s, "onboard.max_observation_age_s");
}

/// Heading of the reference's first leg (rad, NED): where a shape points by default.
double FirstLegHeading(const ReferenceSpec& ref) {
  const Vector2d d = ref.waypoints[1] - ref.waypoints[0];
  return std::atan2(d.y(), d.x());
}

/// A shape's own rules, at its path; fills in the default heading.
void CheckShape(const Checker& c, const std::string& path, ShapeSpec& shape,
                const ReferenceSpec& ref) {
  if (std::isnan(shape.heading_rad)) shape.heading_rad = FirstLegHeading(ref);
  c.Positive(shape.spacing_m, path + ".spacing");
  c.InRange(shape.wedge_angle_deg, path + ".angle_deg", 0.0, 180.0, true, true);
  if (shape.columns < 0)
    c.Fail(path + ".columns", "must be >= 0, got " + std::to_string(shape.columns));
  if (!std::isfinite(shape.heading_rad)) c.Fail(path + ".heading_deg", "must be finite");
  try {
    shape.Validate();
  } catch (const std::invalid_argument& e) {
    c.Fail(path, e.what());
  }
}

/// Sets the vehicles' offsets from formation.shape (the leader in slot 0,
/// the others in listed order) and builds δ(t) from formation.changes. Runs
/// after Validate, so the vehicles, the leader and the reference are sound.
void BuildFormation(const Reader& r, Scenario& s) {
  const Checker c(r);
  FormationShapeSpec& fs = s.formation_shape;
  const int n = static_cast<int>(s.vehicles.size());
  if (fs.has_shape) {
    CheckShape(c, "formation.shape", fs.shape, s.reference);
    for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
      const std::string p = Index("vehicles", k) + ".offset";
      if (r.Has(p)) {
        c.Fail(p, "formation.shape (line " + std::to_string(r.LineFor("formation.shape")) +
                      ") sets every offset; give one or the other");
      }
    }
    const std::vector<Vector2d> slots = ShapeSlots(fs.shape, n);
    int next = 1;
    for (VehicleSpec& v : s.vehicles) v.offset = v.leader ? slots[0] : slots[next++];
  }
  std::vector<Vector2d> current;
  for (const VehicleSpec& v : s.vehicles) current.push_back(v.offset);
  std::vector<FormationStage> stages;
  double free_from = 0.0;
  for (std::size_t k = 0; k < fs.changes.size(); ++k) {
    FormationChangeSpec& ch = fs.changes[k];
    const std::string p = Index("formation.changes", k);
    c.InRange(ch.at_s, p + ".at_s", free_from, s.duration_s);
    c.NonNegative(ch.duration_s, p + ".duration_s");
    if (!std::isfinite(ch.duration_s)) c.Fail(p + ".duration_s", "must be finite");
    CheckShape(c, p + ".shape", ch.shape, s.reference);
    const std::vector<Vector2d> slots = ShapeSlots(ch.shape, n);
    const std::vector<int> take = AssignSlots(current, slots);
    FormationStage st;
    st.at_s = ch.at_s;
    st.duration_s = ch.duration_s;
    for (int v = 0; v < n; ++v) st.offsets.push_back(slots[static_cast<std::size_t>(take[v])]);
    current = st.offsets;
    stages.push_back(std::move(st));
    free_from = ch.at_s + ch.duration_s;
  }
  std::vector<Vector2d> initial;
  for (const VehicleSpec& v : s.vehicles) initial.push_back(v.offset);
  s.schedule = FormationSchedule(std::move(initial), std::move(stages));
}

/// Depths: only a 6-DOF model has them; within [0, 100] m; changes in order.
void ValidateDepth(const Checker& c, const Scenario& s) {
  const bool six = s.six_dof();
  auto depth = [&](double z, const std::string& path, bool offset) {
    if (!six && z != 0.0) {
      c.Fail(path, "a depth needs model " + std::string(kModelBlueRov2) + " (the 3-DOF model " +
                       std::string(kModelBlueRov1) + " stays in the horizontal plane)");
    }
    if (offset) {
      c.InRange(z, path, -kMaxDepthM, kMaxDepthM);
    } else {
      c.InRange(z, path, 0.0, kMaxDepthM);
    }
  };
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    depth(s.vehicles[k].initial_depth, Index("vehicles", k) + ".initial_depth", false);
    depth(s.vehicles[k].depth_offset, Index("vehicles", k) + ".offset[2]", true);
  }
  depth(s.reference.depth.initial_m, "reference.depth_m", false);
  double free_from = 0.0;
  for (std::size_t k = 0; k < s.reference.depth.changes.size(); ++k) {
    const DepthChange& d = s.reference.depth.changes[k];
    const std::string p = Index("reference.depth_changes", k);
    if (!six) c.Fail(p, "a depth change needs model " + std::string(kModelBlueRov2));
    c.InRange(d.at_s, p + ".at_s", free_from, s.duration_s);
    c.InRange(d.duration_s, p + ".duration_s", 0.0, 1e6);
    depth(d.to_m, p + ".to_m", false);
    free_from = d.at_s + d.duration_s;
  }
  // The reference plus an offset must stay in the water and above 100 m.
  double lo = s.reference.depth.initial_m, hi = lo;
  for (const DepthChange& d : s.reference.depth.changes) {
    lo = std::min(lo, d.to_m);
    hi = std::max(hi, d.to_m);
  }
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const double dz = s.vehicles[k].depth_offset;
    if (lo + dz < 0.0) {
      c.Fail(Index("vehicles", k) + ".offset[2]",
             "puts the vehicle above the surface (reference depth " + FormatNumber(lo) +
                 " m + offset " + FormatNumber(dz) + " m)");
    }
    if (hi + dz > kMaxDepthM) {
      c.Fail(Index("vehicles", k) + ".offset[2]",
             "puts the vehicle below " + FormatNumber(kMaxDepthM) + " m (reference depth " +
                 FormatNumber(hi) + " m + offset " + FormatNumber(dz) + " m)");
    }
  }
}

void Validate(const Reader& r, const Scenario& s) {
  const Checker c(r);
  if (s.name.empty()) c.Fail("name", "must not be empty");
  c.Positive(s.duration_s, "duration_s");
  ValidateRates(c, s);
  if (s.model != kModelBlueRov1 && s.model != kModelBlueRov2) {
    c.Fail("model", "unsupported model " + Quote(s.model) + "; available: " +
                        std::string(kModelBlueRov1) + ", " + std::string(kModelBlueRov2));
  }
  ValidateDepth(c, s);
  if (!s.six_dof() && r.Has("attitude")) {
    c.Fail("attitude", "roll and pitch exist only in model " + std::string(kModelBlueRov2));
  }
  c.NonNegative(s.attitude.k_angle, "attitude.k_angle");
  c.NonNegative(s.attitude.k_rate, "attitude.k_rate");
  if (s.six_dof() && r.Has("vehicle")) {
    c.Fail("vehicle", "mass, damping and tau_max describe " + std::string(kModelBlueRov1) + "; " +
                          std::string(kModelBlueRov2) + " has its published parameters");
  }
  c.Positive(s.vehicle.mass_diag, "vehicle.mass");
  c.NonNegative(s.vehicle.damping_diag, "vehicle.damping");
  c.Positive(s.vehicle.tau_max, "vehicle.tau_max");
  ValidateVehicles(c, r, s);
  ValidateGraph(c, s);
  ValidateFaults(c, s);
  ValidateReference(c, s.reference);
  ValidateController(c, s.controller);
  ValidateGeometry(c, s);
  ValidateSensors(c, s.sensors);

  // The parameter structs' own rules (common/control, common/model). The
  // checks above cover them with a line per field; these catch any rule added
  // there later, reported at the section.
  CheckOwnRules(c, "vehicle", s.vehicle);
  CheckOwnRules(c, "controller", s.controller);
  CheckOwnRules(c, "collision_avoidance", s.collision_avoidance);
  CheckOwnRules(c, "obstacle_avoidance", s.obstacle_avoidance);
  CheckOwnRules(c, "obstacle_repulsion", s.obstacle_repulsion);
  CheckOwnRules(c, "formation", s.formation);
  ValidateChannel(c, s);
}

}  // namespace

// ------------------------------------------------------------------ Scenario

const VehicleSpec& Scenario::Vehicle(int id) const {
  const auto it = std::find_if(vehicles.begin(), vehicles.end(),
                               [id](const VehicleSpec& v) { return v.id == id; });
  if (it == vehicles.end()) {
    throw std::out_of_range("scenario '" + name + "' has no vehicle with id " + std::to_string(id));
  }
  return *it;
}

std::vector<int> CutOffFromReference(const Scenario& s, const std::vector<int>& lost) {
  auto is_lost = [&](int id) { return std::find(lost.begin(), lost.end(), id) != lost.end(); };
  const int active = ActiveLeader(s.LeaderId(), s.faults.leader_successors, lost);
  // Information flows j -> i when i senses j: a live vehicle reaches the
  // reference if it senses it or senses a live vehicle that does (fixed point).
  std::set<int> reached;
  if (active != 0) reached.insert(active);
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [i, js] : s.graph.senses) {
      if (reached.count(i) || is_lost(i)) continue;
      if (std::any_of(js.begin(), js.end(),
                      [&](int j) { return reached.count(j) != 0 && !is_lost(j); })) {
        reached.insert(i);
        grew = true;
      }
    }
  }
  std::vector<int> cut_off;
  for (const VehicleSpec& v : s.vehicles)
    if (!is_lost(v.id) && !reached.count(v.id)) cut_off.push_back(v.id);
  std::sort(cut_off.begin(), cut_off.end());  // ascending, whatever the vehicles' order
  return cut_off;
}

std::vector<SinglePointOfFailure> SinglePointsOfFailure(const Scenario& s) {
  std::vector<SinglePointOfFailure> out;
  std::vector<VehicleSpec> sorted = s.vehicles;
  std::sort(sorted.begin(), sorted.end(),
            [](const VehicleSpec& a, const VehicleSpec& b) { return a.id < b.id; });
  for (const VehicleSpec& v : sorted) {
    std::vector<int> cut = CutOffFromReference(s, {v.id});
    if (!cut.empty()) out.push_back({v.id, std::move(cut)});
  }
  return out;
}

int Scenario::LeaderId() const {
  const auto it =
      std::find_if(vehicles.begin(), vehicles.end(), [](const VehicleSpec& v) { return v.leader; });
  if (it == vehicles.end()) throw std::logic_error("scenario '" + name + "' has no leader");
  return it->id;
}

std::vector<int> Scenario::Senses(int id) const {
  const auto it = graph.senses.find(id);
  return it == graph.senses.end() ? std::vector<int>{} : it->second;
}

bool Scenario::SensesReference(int id) const {
  return std::find(graph.reference.begin(), graph.reference.end(), id) != graph.reference.end();
}

std::uint64_t Scenario::Steps() const {
  const long long n = std::llround(duration_s * rates.control_hz);
  return n > 0 ? static_cast<std::uint64_t>(n) : 0;
}

// ------------------------------------------------------------------- loading

namespace {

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

Scenario ParseScenario(const std::string& yaml_text, const std::string& origin) {
  Reader r(origin);
  Node doc;
  try {
    YAML::Mark second;
    const int docs = CountDocuments(r, yaml_text, second);
    if (docs > 1) {
      r.FailLine(second.line + 1, "", "more than one YAML document; a scenario holds exactly one");
    }
    if (docs == 1) doc = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    r.FailLine(e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (!doc || doc.IsNull()) {
    r.FailLine(1, "", "the document is empty; expected a mapping with at least name and vehicles");
  }
  Scenario s;
  try {
    ParseRoot(r, doc, s);
  } catch (const YAML::Exception& e) {  // not expected: the reader checks types first
    r.FailLine(e.mark.line + 1, "", e.msg);
  }
  Validate(r, s);
  BuildFormation(r, s);
  s.source = origin;
  return s;
}

Scenario LoadScenario(const std::string& path) {
  std::error_code fs_error;
  if (std::filesystem::is_directory(path, fs_error)) {
    throw ScenarioError(path + ": cannot read the scenario file: it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ScenarioError(path +
                        ": cannot open the scenario file: " + std::generic_category().message(err));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read the scenario file");
  return ParseScenario(text.str(), path);
}

}  // namespace shoal
