#include "sim/checkpoint.h"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <initializer_list>
#include <limits>
#include <type_traits>
#include <utility>

#include "common/fingerprint.h"

namespace parasim::sim {

namespace {

constexpr const char* kMagic = "parasim-checkpoint";
constexpr const char* kChecksumKey = "checksum";

// The names enums are written with: the writer's and the reader's one table.
template <typename E>
using Names = std::initializer_list<std::pair<E, const char*>>;
constexpr Names<physics::CanopyStatus> kCanopyStatuses = {
    {physics::CanopyStatus::kStowed, "stowed"},
    {physics::CanopyStatus::kInflating, "inflating"},
    {physics::CanopyStatus::kOpen, "open"},
    {physics::CanopyStatus::kReleased, "released"}};
constexpr Names<EventKind> kEventKinds = {
    {EventKind::kTimeline, "timeline"},   {EventKind::kCommand, "command"},
    {EventKind::kTouchdown, "touchdown"}, {EventKind::kAnomaly, "anomaly"},
    {EventKind::kDeployed, "deployed"},   {EventKind::kLineStretch, "line_stretch"},
    {EventKind::kInflated, "inflated"},   {EventKind::kDisreefed, "disreefed"},
    {EventKind::kReleased, "released"},   {EventKind::kBridleCut, "bridle_cut"},
    {EventKind::kPeakLoad, "peak_load"}};
constexpr Names<ModelKind> kModels = {{ModelKind::kSm1, "sm1"}, {ModelKind::kSm2, "sm2"}};
constexpr Names<mission::ActionKind> kActionKinds = {
    {mission::ActionKind::kMark, "mark"},
    {mission::ActionKind::kSnatch, "snatch"},
    {mission::ActionKind::kDisreef, "disreef"},
    {mission::ActionKind::kRelease, "release"},
    {mission::ActionKind::kBridleCut, "bridle_cut"},
    {mission::ActionKind::kMassChange, "mass_change"}};

std::string DoubleText(double v) {
  char text[48];
  std::snprintf(text, sizeof text, "%a", v);  // exact: every bit of the double
  return text;
}

std::string QuotedText(const std::string& s) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u > 0x20 && u < 0x7f && c != '%' && c != '"') {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    }
  }
  return out + "\"";
}

// What went wrong where, inside the reader; DecodeCheckpoint turns it into a Status.
struct ParseError {
  int line;
  std::string what;
};

// ---- the two archives: the same calls write a blob or read one ------------------------------

class Writer {
 public:
  std::string text;

  void Double(const char* key, const double& v) { Line(key, DoubleText(v)); }
  void Doubles(const char* key, std::initializer_list<const double*> values) {
    std::string tokens;
    for (const double* v : values) tokens += (tokens.empty() ? "" : " ") + DoubleText(*v);
    Line(key, tokens);
  }
  void Array(const char* key, const double* values, int n) {
    std::string tokens;
    for (int i = 0; i < n; ++i) tokens += (i ? " " : "") + DoubleText(values[i]);
    Line(key, tokens);
  }
  template <typename Record, std::size_t N>
  void Columns(const char* key, const Record& r, const NumberColumn<Record> (&columns)[N]) {
    std::string tokens;
    for (const NumberColumn<Record>& c : columns) {
      tokens += (tokens.empty() ? "" : " ") + DoubleText(r.*c.member);
    }
    Line(key, tokens);
  }
  void Optional(const char* key, const std::optional<double>& v) {
    Line(key, v ? DoubleText(*v) : "none");
  }
  template <typename Int>
  void Integer(const char* key, const Int& v) {
    Line(key, std::to_string(v));
  }
  void Bool(const char* key, const bool& v) { Line(key, v ? "1" : "0"); }
  void String(const char* key, const std::string& v) { Line(key, QuotedText(v)); }
  template <typename E>
  void Enum(const char* key, const E& v, Names<E> names) {
    for (const auto& [value, name] : names) {
      if (value == v) return Line(key, name);
    }
    Line(key, "?");  // not reached: every value has its name
  }
  void DoubleList(const char* key, const std::vector<double>& v) {
    std::string tokens = std::to_string(v.size());
    for (double x : v) tokens += " " + DoubleText(x);
    Line(key, tokens);
  }
  void OptionalList(const char* key, const std::vector<std::optional<double>>& v) {
    std::string tokens = std::to_string(v.size());
    for (const std::optional<double>& x : v) tokens += " " + (x ? DoubleText(*x) : "none");
    Line(key, tokens);
  }
  void BoolList(const char* key, const std::vector<bool>& v) {
    std::string tokens = std::to_string(v.size());
    for (bool x : v) tokens += x ? " 1" : " 0";
    Line(key, tokens);
  }
  void IntList(const char* key, const std::vector<int>& v) {
    std::string tokens = std::to_string(v.size());
    for (int x : v) tokens += " " + std::to_string(x);
    Line(key, tokens);
  }
  /// "key n", then each item as `item` writes it.
  template <typename T, typename Fn>
  void List(const char* key, const std::vector<T>& items, Fn item) {
    Line(key, std::to_string(items.size()));
    for (const T& x : items) item(const_cast<T&>(x));  // the writer only reads it
  }
  /// "key none", or "key present" and the value as `item` writes it.
  template <typename T, typename Fn>
  void Maybe(const char* key, const std::optional<T>& v, Fn item) {
    Line(key, v ? "present" : "none");
    if (v) item(const_cast<T&>(*v));
  }

 private:
  void Line(const char* key, const std::string& tokens) {
    text += key;
    text += ' ';
    text += tokens;
    text += '\n';
  }
};

class Reader {
 public:
  // lines: the blob's lines between its header and its checksum; first_line: the number of the
  // first of them in the blob.
  Reader(std::vector<std::string> lines, int first_line)
      : lines_(std::move(lines)), first_line_(first_line) {}

  void Double(const char* key, double& v) { v = ParseDouble(One(key)); }
  void Doubles(const char* key, std::initializer_list<double*> values) {
    const std::vector<std::string> t = Tokens(key, values.size());
    size_t i = 0;
    for (double* v : values) *v = ParseDouble(t[i++]);
  }
  void Array(const char* key, double* values, int n) {
    const std::vector<std::string> t = Tokens(key, static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) values[i] = ParseDouble(t[static_cast<size_t>(i)]);
  }
  template <typename Record, std::size_t N>
  void Columns(const char* key, Record& r, const NumberColumn<Record> (&columns)[N]) {
    const std::vector<std::string> t = Tokens(key, N);
    for (std::size_t i = 0; i < N; ++i) r.*columns[i].member = ParseDouble(t[i]);
  }
  void Optional(const char* key, std::optional<double>& v) { v = ParseOptional(One(key)); }
  template <typename Int>
  void Integer(const char* key, Int& v) {
    const std::string t = One(key);
    char* end = nullptr;
    errno = 0;
    if constexpr (std::is_signed_v<Int>) {
      const long long x = std::strtoll(t.c_str(), &end, 10);
      if (t.empty() || *end != '\0' || errno == ERANGE || x < std::numeric_limits<Int>::min() ||
          x > std::numeric_limits<Int>::max()) {
        Fail("'" + t + "' is not an integer of the range " + key + " takes");
      }
      v = static_cast<Int>(x);
    } else {
      const unsigned long long x = std::strtoull(t.c_str(), &end, 10);
      if (t.empty() || t[0] == '-' || *end != '\0' || errno == ERANGE ||
          x > std::numeric_limits<Int>::max()) {
        Fail("'" + t + "' is not a non-negative integer of the range " + key + " takes");
      }
      v = static_cast<Int>(x);
    }
  }
  void Bool(const char* key, bool& v) { v = ParseBool(One(key)); }
  void String(const char* key, std::string& v) { v = ParseString(One(key)); }
  template <typename E>
  void Enum(const char* key, E& v, Names<E> names) {
    const std::string t = One(key);
    for (const auto& [value, name] : names) {
      if (t == name) {
        v = value;
        return;
      }
    }
    Fail("'" + t + "' is not a value of " + key);
  }
  void DoubleList(const char* key, std::vector<double>& v) {
    v.clear();
    for (const std::string& t : CountedTokens(key)) v.push_back(ParseDouble(t));
  }
  void OptionalList(const char* key, std::vector<std::optional<double>>& v) {
    v.clear();
    for (const std::string& t : CountedTokens(key)) v.push_back(ParseOptional(t));
  }
  void BoolList(const char* key, std::vector<bool>& v) {
    v.clear();
    for (const std::string& t : CountedTokens(key)) v.push_back(ParseBool(t));
  }
  void IntList(const char* key, std::vector<int>& v) {
    v.clear();
    for (const std::string& t : CountedTokens(key)) {
      char* end = nullptr;
      errno = 0;
      const long x = std::strtol(t.c_str(), &end, 10);
      if (t.empty() || *end != '\0' || errno == ERANGE || x < INT32_MIN || x > INT32_MAX) {
        Fail("'" + t + "' is not an integer");
      }
      v.push_back(static_cast<int>(x));
    }
  }
  template <typename T, typename Fn>
  void List(const char* key, std::vector<T>& items, Fn item) {
    size_t n = 0;
    Integer(key, n);
    // Each item takes at least one line: a count beyond the lines left is a corrupt count, not
    // something to allocate for.
    if (n > lines_.size() - next_) Fail(std::to_string(n) + " items, but the blob ends before");
    items.clear();
    for (size_t i = 0; i < n; ++i) item(items.emplace_back());
  }
  template <typename T, typename Fn>
  void Maybe(const char* key, std::optional<T>& v, Fn item) {
    const std::string t = One(key);
    if (t == "none") {
      v.reset();
    } else if (t == "present") {
      item(v.emplace());
    } else {
      Fail("expected 'none' or 'present', found '" + t + "'");
    }
  }

  bool at_end() const { return next_ == lines_.size(); }
  [[noreturn]] void Fail(const std::string& what) const {
    throw ParseError{first_line_ + static_cast<int>(next_) - 1, what};
  }

 private:
  // The tokens of the next line, which must be `key`'s.
  std::vector<std::string> Line(const char* key) {
    if (next_ >= lines_.size()) {
      throw ParseError{first_line_ + static_cast<int>(next_),
                       std::string("expected '") + key + "', found the end"};
    }
    const std::string& line = lines_[next_++];
    std::vector<std::string> tokens;
    size_t at = 0;
    while (at <= line.size()) {
      const size_t space = line.find(' ', at);
      const size_t end = space == std::string::npos ? line.size() : space;
      tokens.push_back(line.substr(at, end - at));
      at = end + 1;
    }
    if (tokens[0] != key) {
      Fail(std::string("expected '") + key + "', found '" + tokens[0].substr(0, 60) + "'");
    }
    tokens.erase(tokens.begin());
    return tokens;
  }
  std::vector<std::string> Tokens(const char* key, size_t n) {
    std::vector<std::string> t = Line(key);
    if (t.size() != n) {
      Fail(std::string(key) + " takes " + std::to_string(n) + " values, found " +
           std::to_string(t.size()));
    }
    return t;
  }
  std::string One(const char* key) { return Tokens(key, 1)[0]; }
  // "key n v1 ... vn": v1 ... vn.
  std::vector<std::string> CountedTokens(const char* key) {
    std::vector<std::string> t = Line(key);
    char* end = nullptr;
    const unsigned long long n = t.empty() ? 0 : std::strtoull(t[0].c_str(), &end, 10);
    if (t.empty() || t[0].empty() || t[0][0] == '-' || *end != '\0' || n != t.size() - 1) {
      Fail(std::string(key) + ": a count and that many values expected");
    }
    t.erase(t.begin());
    return t;
  }
  double ParseDouble(const std::string& t) const {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0') Fail("'" + t.substr(0, 60) + "' is not a number");
    return v;
  }
  std::optional<double> ParseOptional(const std::string& t) const {
    if (t == "none") return std::nullopt;
    return ParseDouble(t);
  }
  bool ParseBool(const std::string& t) const {
    if (t != "0" && t != "1") Fail("'" + t.substr(0, 60) + "' is not 0 or 1");
    return t == "1";
  }
  std::string ParseString(const std::string& t) const {
    if (t.size() < 2 || t.front() != '"' || t.back() != '"') {
      Fail("'" + t.substr(0, 60) + "' is not a quoted string");
    }
    std::string out;
    for (size_t i = 1; i + 1 < t.size(); ++i) {
      if (t[i] != '%') {
        out += t[i];
        continue;
      }
      auto hex = [&](char c) {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        Fail("a bad %XX escape in a string");
      };
      if (i + 2 >= t.size() - 1) Fail("a bad %XX escape in a string");
      out += static_cast<char>(hex(t[i + 1]) * 16 + hex(t[i + 2]));
      i += 2;
    }
    return out;
  }

  std::vector<std::string> lines_;
  int first_line_;
  size_t next_ = 0;
};

// ---- the format: every field, once, for both archives ---------------------------------------

template <typename A>
void Visit(A& a, EventRecord& e) {
  a.String("event.name", e.name);
  a.Enum("event.kind", e.kind, kEventKinds);
  a.String("event.parachute", e.parachute);
  a.String("event.what", e.what);
  a.Doubles("event.flight", {&e.time_s, &e.altitude_m, &e.airspeed_m_s, &e.load_factor_g,
                             &e.riser_force_N, &e.parachute_riser_force_N});
}

template <typename A>
void Visit(A& a, Sample& s) {
  // The time history's columns, in their order (sim/results.h).
  a.Columns("sample.payload", s, kPayloadColumns);
  a.Doubles("sample.sensor_truth",
            {&s.specific_force_B_m_s2.x(), &s.specific_force_B_m_s2.y(),
             &s.specific_force_B_m_s2.z(), &s.angular_acceleration_B_rad_s2.x(),
             &s.angular_acceleration_B_rad_s2.y(), &s.angular_acceleration_B_rad_s2.z(),
             &s.cg_B_m.x(), &s.cg_B_m.y(), &s.cg_B_m.z(), &s.static_pressure_Pa});
  a.Bool("sample.has_geodetic", s.has_geodetic);
  a.Doubles("sample.geodetic", {&s.latitude_deg, &s.longitude_deg});
  a.List("sample.parachutes", s.parachutes, [&](ParachuteSample& p) {
    a.Enum("sample.parachute.status", p.status, kCanopyStatuses);
    a.Integer("sample.parachute.stage", p.stage);
    a.Columns("sample.parachute.loads", p, kParachuteLoadColumns);
    a.Bool("sample.parachute.taut", p.taut);
    a.Bool("sample.parachute.has_canopy_attitude", p.has_canopy_attitude);
    a.Columns("sample.parachute.canopy", p, kCanopyColumns);
  });
}

template <typename A>
void Visit(A& a, const char* key, Peak& p) {
  a.Doubles(key, {&p.value, &p.time_s, &p.altitude_m});
}

template <typename A>
void Visit(A& a, physics::Sm1Mode& m) {
  a.Double("mode.mass_kg", m.mass.mass_kg);
  a.Array("mode.inertia_kg_m2", m.mass.inertia_kg_m2.data(), 9);
  a.Array("mode.cg_B_m", m.mass.cg_B_m.data(), 3);
  a.List("mode.parachutes", m.parachutes, [&](physics::ParachuteMode& p) {
    a.Enum("mode.parachute.status", p.status, kCanopyStatuses);
    a.Integer("mode.parachute.stage", p.stage);
    a.Doubles("mode.parachute.fill",
              {&p.fill.start_time_s, &p.fill.fill_time_s, &p.fill.start_fraction,
               &p.fill.target_fraction, &p.fill.exponent});
    a.Bool("mode.parachute.taut", p.taut);
    a.Doubles("mode.parachute.load_path", {&p.stiffness_N_m, &p.damping_N_s_m});
    a.Integer("mode.parachute.bridles_left", p.bridles_left);
    a.Integer("mode.parachute.taut_elements", p.taut_elements);
  });
}

template <typename A>
void Visit(A& a, solver::IdaStats& s) {
  a.Integer("solver.steps", s.steps);
  a.Integer("solver.residual_evals", s.residual_evals);
  a.Integer("solver.jacobian_evals", s.jacobian_evals);
  a.Integer("solver.jacobian_residual_evals", s.jacobian_residual_evals);
  a.Integer("solver.nonlinear_iterations", s.nonlinear_iterations);
  a.Integer("solver.linear_setups", s.linear_setups);
  a.Integer("solver.restarts", s.restarts);
  a.Integer("solver.root_evals", s.root_evals);
  a.Integer("solver.error_test_failures", s.error_test_failures);
  a.Integer("solver.nonlinear_failures", s.nonlinear_failures);
  a.Double("solver.last_step_s", s.last_step_s);
  a.Integer("solver.last_order", s.last_order);
}

template <typename A>
void Visit(A& a, DescentModelState& m) {
  a.List("model.wind", m.wind, [&](physics::WindSample& w) {
    a.Doubles("model.wind.sample", {&w.altitude_m, &w.north_m_s, &w.east_m_s});
  });
  a.Integer("model.table_watch.count", m.table_watch.count);
  a.Doubles("model.table_watch.first",
            {&m.table_watch.first_t_s, &m.table_watch.first_deg, &m.table_watch.first_beta_deg});
  a.String("model.table_watch.first_what", m.table_watch.first_what);
  a.Maybe("model.gusts", m.gusts, [&](physics::GustField::State& g) {
    physics::NormalGenerator::State& noise = g.turbulence.noise;
    for (std::uint64_t& word : noise.uniform) a.Integer("model.gusts.uniform", word);
    a.Double("model.gusts.spare", noise.spare);
    a.Bool("model.gusts.has_spare", noise.has_spare);
    a.Double("model.gusts.x_u", g.turbulence.x_u);
    a.Array("model.gusts.x_v", g.turbulence.x_v.data(), 2);
    a.Array("model.gusts.x_w", g.turbulence.x_w.data(), 2);
    a.Integer("model.gusts.generated", g.turbulence.samples);
    a.Integer("model.gusts.invalid_queries", g.invalid_queries);
    a.Integer("model.gusts.clamped_queries", g.clamped_queries);
    a.List("model.gusts.samples", g.samples,
           [&](Eigen::Vector3d& v) { a.Array("g", v.data(), 3); });
  });
}

// A random stream by its whole state (the writer reads it, the reader sets it).
template <typename A>
void Visit(A& a, const char* key, physics::NormalGenerator& g) {
  physics::NormalGenerator::State state = g.state();
  const std::string uniform = std::string(key) + ".uniform", spare = std::string(key) + ".spare",
                    has_spare = std::string(key) + ".has_spare";
  for (std::uint64_t& word : state.uniform) a.Integer(uniform.c_str(), word);
  a.Double(spare.c_str(), state.spare);
  a.Bool(has_spare.c_str(), state.has_spare);
  g.set_state(state);
}

template <typename A>
void Visit(A& a, mission::Action& x) {
  a.Enum("action.kind", x.kind, kActionKinds);
  a.String("action.parachute", x.parachute);
  a.Integer("action.count", x.count);
  a.Optional("action.mass_kg", x.mass_change.mass_kg);
  a.Maybe("action.inertia_kg_m2", x.mass_change.inertia_kg_m2,
          [&](Eigen::Matrix3d& m) { a.Array("inertia", m.data(), 9); });
  a.Maybe("action.cg_B_m", x.mass_change.cg_B_m,
          [&](Eigen::Vector3d& v) { a.Array("cg", v.data(), 3); });
}

template <typename A>
void Visit(A& a, HilState& h) {
  a.List("hil.sensors", h.sensors, [&](SensorChannelState& c) {
    a.Array("sensor.accelerometer_bias", c.imu.accelerometer_bias.data(), 3);
    a.Array("sensor.gyroscope_bias", c.imu.gyroscope_bias.data(), 3);
    Visit(a, "sensor.imu_noise", c.imu.noise);
    a.Bool("sensor.barometer_started", c.barometer.started);
    a.Double("sensor.barometer_lagged_pressure_Pa", c.barometer.lagged_pressure_Pa);
    Visit(a, "sensor.barometer_noise", c.barometer.noise);
    Visit(a, "sensor.gnss_noise", c.gnss.noise);
    a.Doubles("sensor.grid", {&c.next_due_s, &c.last_time_s});
    a.Bool("sensor.sampled", c.sampled);
  });
  a.List("hil.gnss_history", h.gnss_history, [&](sensors::GnssTruth& g) {
    a.Doubles("truth", {&g.time_s, &g.north_m, &g.east_m, &g.altitude_m, &g.v_E_m_s.x(),
                        &g.v_E_m_s.y(), &g.v_E_m_s.z()});
  });
  a.OptionalList("hil.pyro_fired_s", h.pyro_fired_s);
}

template <typename A>
void Visit(A& a, SimulationState& s) {
  a.String("mission", s.mission_fingerprint);
  a.String("mission_name", s.mission_name);
  a.Enum("model", s.model, kModels);
  a.Optional("stop_altitude_m", s.stop_altitude_m);
  a.Double("output_interval_s", s.output_interval_s);
  a.Double("max_time_s", s.max_time_s);
  a.Double("sample_origin_s", s.sample_origin_s);
  a.Integer("sample_index", s.sample_index);

  a.Double("t_s", s.t_s);
  a.DoubleList("y", s.y);
  Visit(a, s.mode);

  a.DoubleList("atmosphere_kinks_m", s.atmosphere_kinks_m);
  a.BoolList("event_fired", s.event_fired);
  a.OptionalList("event_due_s", s.event_due_s);
  a.DoubleList("fill_end_s", s.fill_end_s);
  a.List("commanded", s.commanded, [&](CommandTrace& c) {
    a.Optional("commanded.deployed_s", c.deployed_s);
    a.Optional("commanded.disreefed_s", c.disreefed_s);
    a.Optional("commanded.released_s", c.released_s);
    a.Optional("commanded.bridles_cut_s", c.bridles_cut_s);
  });
  a.IntList("timeline_disreefs", s.timeline_disreefs);
  a.IntList("timeline_bridles_cut", s.timeline_bridles_cut);
  a.List("inflations", s.inflations, [&](InflationWatch& w) {
    a.Bool("inflation.open", w.open);
    a.Bool("inflation.filled", w.filled);
    a.Integer("inflation.stage", w.stage);
    a.Bool("inflation.has_peak", w.has_peak);
    Visit(a, w.peak);
  });
  a.BoolList("line_stretch_pending", s.line_stretch_pending);

  Visit(a, s.current);
  a.List("events", s.events, [&](EventRecord& e) { Visit(a, e); });
  Visit(a, "peaks.load_factor_g", s.peaks.load_factor_g);
  a.List("peaks.riser_force_N", s.peaks.riser_force_N, [&](Peak& p) { Visit(a, "peak", p); });
  a.List("peaks.canopy_force_N", s.peaks.canopy_force_N, [&](Peak& p) { Visit(a, "peak", p); });
  a.List("warnings", s.warnings, [&](std::string& w) { a.String("warning", w); });
  a.List("anomalies", s.anomalies, [&](std::string& w) { a.String("anomaly", w); });
  a.OptionalList("active_since_s", s.active_since_s);
  a.BoolList("riser_loaded", s.riser_loaded);
  a.BoolList("strain_reported", s.strain_reported);
  a.Integer("riser_switches", s.riser_switches);
  Visit(a, s.solver_stats);
  Visit(a, s.model_state);
  a.List("pending_commands", s.pending_commands, [&](ScheduledCommand& c) {
    a.Double("pending.due_s", c.due_s);
    a.String("pending.name", c.name);
    a.List("pending.actions", c.actions, [&](mission::Action& x) { Visit(a, x); });
  });
  Visit(a, s.hil);
}

std::string ChecksumOf(const std::string& text) { return Fingerprint().Add(text).Text(); }

}  // namespace

std::string EncodeCheckpoint(const SimulationState& state) {
  Writer w;
  w.text = std::string(kMagic) + " " + std::to_string(kCheckpointVersion) + "\n";
  Visit(w, const_cast<SimulationState&>(state));  // the writer only reads it
  w.text += std::string(kChecksumKey) + " " + ChecksumOf(w.text) + "\n";
  return std::move(w.text);
}

StatusOr<SimulationState> DecodeCheckpoint(const std::string& blob) {
  auto error = [](int line, const std::string& what) {
    return InvalidArgumentError("not a checkpoint this build can restore" +
                                (line > 0 ? " (line " + std::to_string(line) + ")" : "") + ": " +
                                what);
  };
  if (blob.empty()) return error(0, "the checkpoint is empty");
  const size_t first_end = blob.find('\n');
  const std::string first = blob.substr(0, first_end);
  const std::string magic = std::string(kMagic) + " ";
  if (first.rfind(magic, 0) != 0) {
    return error(1, "it does not begin with '" + std::string(kMagic) + "'");
  }
  if (first != magic + std::to_string(kCheckpointVersion)) {
    return error(1, "format version '" + first.substr(magic.size(), 20) + "'; this build reads " +
                        std::to_string(kCheckpointVersion));
  }
  // The checksum line ends the blob: without it the blob was cut short.
  const std::string checksum_key = "\n" + std::string(kChecksumKey) + " ";
  const size_t at = blob.rfind(checksum_key);
  if (blob.back() != '\n' || at == std::string::npos ||
      blob.find('\n', at + checksum_key.size()) != blob.size() - 1) {
    return error(0, "it is truncated (it does not end with its checksum line)");
  }
  const std::string body = blob.substr(0, at + 1);
  const std::string stated =
      blob.substr(at + checksum_key.size(), blob.size() - 1 - (at + checksum_key.size()));
  if (stated != ChecksumOf(body)) {
    return error(0, "it is corrupted (its checksum " + stated.substr(0, 40) +
                        " does not match its content's " + ChecksumOf(body) + ")");
  }
  std::vector<std::string> lines;
  for (size_t from = first_end + 1; from < body.size();) {
    const size_t end = body.find('\n', from);
    lines.push_back(body.substr(from, end - from));
    from = end + 1;
  }
  Reader r(std::move(lines), 2);
  SimulationState state;
  try {
    Visit(r, state);
    if (!r.at_end()) r.Fail("more lines than a checkpoint has");
  } catch (const ParseError& e) {
    return error(e.line, e.what);
  }
  return state;
}

}  // namespace parasim::sim
