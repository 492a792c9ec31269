#include "gateway/recordings.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "common/identifier.h"
#include "common/protocol.h"

namespace parasim::gateway {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// events.csv's kind names (server/session/recorder.cc) back to the protocol's EventKind.
std::optional<client::EventKind> KindFromRecording(const std::string& k) {
  using K = client::EventKind;
  static const std::map<std::string, K> kinds = {
      {"timeline", K::kTimelineEvent},
      {"parachute_deployed", K::kParachuteDeployed},
      {"parachute_line_stretch", K::kParachuteLineStretch},
      {"parachute_inflated", K::kParachuteInflated},
      {"parachute_disreefed", K::kParachuteDisreefed},
      {"parachute_released", K::kParachuteReleased},
      {"bridle_cut", K::kBridleCut},
      {"peak_load", K::kPeakLoad},
      {"touchdown", K::kTouchdown},
      {"status", K::kSessionStatusChanged},
      {"fault", K::kSessionFault},
      {"command", K::kCommandApplied},
      {"anomaly", K::kAnomaly}};
  auto it = kinds.find(k);
  if (it != kinds.end()) return it->second;
  return protocol::FromIdlName<client::EventKind>(k);
}

// The status words of state.csv (sim::CsvWriter) as ParachuteStatus values.
double StatusValue(const std::string& s) {
  if (s == "stowed") return 0;
  if (s == "inflating") return 1;
  if (s == "open") return 2;
  if (s == "released") return 3;
  return kNaN;
}

// One CSV line into fields; quoted fields with doubled quotes (events.csv).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(std::move(cur));
  return out;
}

StatusOr<std::string> ReadBounded(const fs::path& path, std::uint64_t max_bytes) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return InvalidArgumentError(path.string() + ": " + ec.message());
  if (size > max_bytes) {
    return Status(StatusCode::kResourceExhausted,
                  path.string() + " has " + std::to_string(size) + " bytes, more than the " +
                      std::to_string(max_bytes) + " the gateway reads");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgumentError(path.string() + ": cannot open");
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

double Number(const std::string& cell) {
  if (cell.empty()) return kNaN;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(cell.c_str(), &end);
  return (end == cell.c_str() || *end != '\0') ? kNaN : v;
}

// "key: value" lines of session.yaml (written by the server, one scalar a line).
std::map<std::string, std::string> ReadFlatYaml(const fs::path& path) {
  std::map<std::string, std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;
    out[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return out;
}

}  // namespace

StatusOr<std::vector<RunFolder>> ListRuns(const std::string& data_dir,
                                          const std::string& session_id) {
  if (Status s = ValidateIdentifier(session_id, "session id"); !s.ok()) return s;
  std::vector<RunFolder> out;
  const fs::path dir = fs::path(data_dir) / session_id;
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || fs::is_symlink(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto pos = name.find("-run-");
    if (pos == std::string::npos || !entry.is_directory()) continue;
    RunFolder f;
    f.path = entry.path().string();
    f.run = static_cast<std::uint32_t>(std::strtoul(name.c_str() + pos + 5, nullptr, 10));
    out.push_back(f);
  }
  std::sort(out.begin(), out.end(),
            [](const RunFolder& a, const RunFolder& b) { return a.path < b.path; });
  return out;
}

std::int64_t EstimateWallTime(const std::vector<WallAnchor>& a, double t, double scale) {
  if (a.empty()) return 0;
  const double ns_per_sim_s = 1e9 / (scale > 0 ? scale : 1.0);
  if (t <= a.front().sim_time_s) {
    return a.front().wall_time_ns -
           static_cast<std::int64_t>((a.front().sim_time_s - t) * ns_per_sim_s);
  }
  if (t >= a.back().sim_time_s) {
    return a.back().wall_time_ns +
           static_cast<std::int64_t>((t - a.back().sim_time_s) * ns_per_sim_s);
  }
  // The last anchor at or before t, and the first after it.
  auto hi = std::upper_bound(a.begin(), a.end(), t,
                             [](double v, const WallAnchor& x) { return v < x.sim_time_s; });
  auto lo = hi - 1;
  const double span = hi->sim_time_s - lo->sim_time_s;
  const double f = span > 0 ? (t - lo->sim_time_s) / span : 0;
  return lo->wall_time_ns +
         static_cast<std::int64_t>(f * static_cast<double>(hi->wall_time_ns - lo->wall_time_ns));
}

StatusOr<RecordedRun> ReadRun(const RunFolder& folder, const std::string& server_id,
                              const std::string& session_id,
                              const std::vector<WallAnchor>& extra_anchors,
                              std::uint64_t max_bytes) {
  RecordedRun run;
  run.run = folder.run;
  const fs::path dir(folder.path);
  const auto info = ReadFlatYaml(dir / "session.yaml");
  if (auto it = info.find("clock_mode"); it != info.end()) run.clock_mode = it->second;
  if (auto it = info.find("time_scale"); it != info.end()) run.time_scale = Number(it->second);
  if (!(run.time_scale > 0)) run.time_scale = 1;

  // Events first: their wall times anchor the rows'.
  std::vector<WallAnchor> anchors = extra_anchors;
  if (fs::exists(dir / "events.csv")) {
    StatusOr<std::string> text = ReadBounded(dir / "events.csv", max_bytes);
    if (!text.ok()) return text.status();
    std::istringstream lines(*text);
    std::string line;
    int n = 0;
    while (std::getline(lines, line)) {
      if (++n == 1) continue;  // header
      if (lines.eof() && !text->empty() && text->back() != '\n') {
        run.warnings.push_back("events.csv: the last line is cut short; skipped");
        break;
      }
      const std::vector<std::string> f = SplitCsv(line);
      if (f.size() < 11) {
        run.warnings.push_back("events.csv line " + std::to_string(n) + ": " +
                               std::to_string(f.size()) + " fields, expected 11; skipped");
        continue;
      }
      client::EventSample e;
      e.server_id = server_id;
      e.session_id = session_id;
      e.run = folder.run;
      e.seq = std::strtoull(f[0].c_str(), nullptr, 10);
      e.sim_time_s = Number(f[1]);
      e.wall_time_ns = std::strtoll(f[2].c_str(), nullptr, 10);
      e.name = f[3];
      e.kind = KindFromRecording(f[4]).value_or(client::EventKind::kTimelineEvent);
      e.parachute_name = f[5];
      e.altitude_m = Number(f[6]);
      e.airspeed_m_s = Number(f[7]);
      e.load_factor_g = Number(f[8]);
      e.riser_force_N = Number(f[9]);
      e.message = f[10];
      anchors.push_back({e.sim_time_s, e.wall_time_ns});
      run.events.push_back(std::move(e));
    }
  }
  std::sort(anchors.begin(), anchors.end(), [](const WallAnchor& a, const WallAnchor& b) {
    return a.sim_time_s < b.sim_time_s ||
           (a.sim_time_s == b.sim_time_s && a.wall_time_ns < b.wall_time_ns);
  });
  // A clock that is not real time has no time scale to speak of: extrapolate 1:1.
  const double scale = run.clock_mode == "REAL_TIME" ? run.time_scale : 1.0;

  StatusOr<std::string> text = ReadBounded(dir / "state.csv", max_bytes);
  if (!text.ok()) return text.status();
  std::istringstream lines(*text);
  std::string line;
  if (!std::getline(lines, line)) {
    return InvalidArgumentError((dir / "state.csv").string() + ": empty (no header line)");
  }
  const std::vector<std::string> header = SplitCsv(line);
  // The parachutes, from their <name>.status columns, in order.
  std::vector<std::string> chutes;
  for (const std::string& c : header) {
    const auto dot = c.find('.');
    if (dot != std::string::npos && c.substr(dot) == ".status") chutes.push_back(c.substr(0, dot));
  }
  run.layout = RowLayout::For(chutes);
  // For every column of the file, the row column it fills (-1: none) and whether it is a status.
  std::vector<int> target(header.size(), -1);
  std::vector<bool> is_status(header.size(), false);
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string key = header[i] == "time_s" ? "sim_time_s" : header[i];
    target[i] = run.layout->Column(key);
    is_status[i] = key.size() > 7 && key.compare(key.size() - 7, 7, ".status") == 0;
  }
  const int t_col = run.layout->Column("sim_time_s");
  int n = 1;
  std::uint64_t seq = 0;
  while (std::getline(lines, line)) {
    ++n;
    if (lines.eof() && text->back() != '\n') {
      run.warnings.push_back("state.csv: the last line is cut short; skipped");
      break;
    }
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != header.size()) {
      return InvalidArgumentError((dir / "state.csv").string() + " line " + std::to_string(n) +
                                  ": " + std::to_string(f.size()) + " fields, the header has " +
                                  std::to_string(header.size()));
    }
    StateRow r;
    r.run = folder.run;
    r.seq = ++seq;  // the recording's own row number: not the stream's seq
    r.values.assign(run.layout->keys.size(), kNaN);
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (target[i] < 0) continue;
      r.values[static_cast<std::size_t>(target[i])] =
          is_status[i] ? StatusValue(f[i]) : Number(f[i]);
    }
    r.wall_time_ns = EstimateWallTime(anchors, r.values[static_cast<std::size_t>(t_col)], scale);
    run.rows.push_back(std::move(r));
  }
  return run;
}

}  // namespace parasim::gateway
