#include "session/recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "common/error.h"
#include "common/identifier.h"
#include "sim/checkpoint.h"

namespace parasim::session {

namespace {

namespace fs = std::filesystem;

const char* EventKindName(EventKind kind) {
  switch (kind) {
    case EventKind::kTimelineEvent:
      return "timeline";
    case EventKind::kParachuteDeployed:
      return "parachute_deployed";
    case EventKind::kParachuteLineStretch:
      return "parachute_line_stretch";
    case EventKind::kParachuteInflated:
      return "parachute_inflated";
    case EventKind::kParachuteDisreefed:
      return "parachute_disreefed";
    case EventKind::kParachuteReleased:
      return "parachute_released";
    case EventKind::kBridleCut:
      return "bridle_cut";
    case EventKind::kPeakLoad:
      return "peak_load";
    case EventKind::kTouchdown:
      return "touchdown";
    case EventKind::kSessionStatusChanged:
      return "status";
    case EventKind::kSessionFault:
      return "fault";
    case EventKind::kCommandApplied:
      return "command";
    case EventKind::kAnomaly:
      return "anomaly";
    case EventKind::kLockstepWatchdog:
      return "lockstep_watchdog";
    case EventKind::kRunFinished:
      return "run_finished";
    default:
      break;
  }
  const char* name = protocol::IdlName(kind);
  return name ? name : "?";
}

// CSV field: quoted, with quotes doubled, so that messages with commas stay one field.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

// A YAML double-quoted scalar: a mission name is the client's text and must stay one value.
std::string YamlQuoted(const std::string& text) {
  static const char* kHex = "0123456789abcdef";
  std::string out = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// "20261221T211402Z": sorts in time order, and is a valid identifier (no ':').
std::string UtcName(int64_t wall_time_ns) {
  const std::time_t seconds = static_cast<std::time_t>(wall_time_ns / 1000000000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  const std::size_t n = std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &utc);
  return n == 0 ? std::string("unknown-time") : std::string(text, n);
}

Status Internal(const std::string& what, const fs::path& path, const std::string& why) {
  return InternalError(what + " " + path.string() + ": " + why);
}

// The session's folder: <canonical data_dir>/<session id>, a real folder (not a symlink).
StatusOr<fs::path> SessionFolder(const std::string& data_dir, const std::string& session_id) {
  if (Status s = ValidateIdentifier(session_id, "session id"); !s.ok()) return s;
  std::error_code ec;
  fs::create_directories(data_dir, ec);
  if (ec) return Internal("cannot create the data directory", data_dir, ec.message());
  // data_dir is the operator's choice and may itself be (or lie under) a symlink: resolved once,
  // and everything below is then checked against the resolved folder.
  const fs::path root = fs::canonical(data_dir, ec);
  if (ec) return Internal("cannot resolve the data directory", data_dir, ec.message());
  const fs::path folder = root / session_id;
  // Defence in depth: the identifier rule already makes this one child of root.
  if (folder.lexically_normal().parent_path() != root) {
    return InvalidArgumentError("session id '" + PrintableExcerpt(session_id) +
                                "' does not name a folder inside the data directory");
  }
  fs::create_directory(folder, ec);
  if (ec) return Internal("cannot create the recording folder", folder, ec.message());
  const fs::file_status status = fs::symlink_status(folder, ec);
  if (ec) return Internal("cannot inspect the recording folder", folder, ec.message());
  if (status.type() != fs::file_type::directory) {
    return InvalidArgumentError(
        "the recording folder " + folder.string() +
        " is not a plain folder (a symbolic link or another kind of file); a recording stays "
        "inside the data directory, so this session is not recorded");
  }
  return folder;
}

// A new run folder under `session_folder`, made by one exclusive mkdir per candidate name.
StatusOr<fs::path> NewRunFolder(const fs::path& session_folder, uint32_t run,
                                int64_t wall_time_ns) {
  const std::string base = UtcName(wall_time_ns) + "-run-" + std::to_string(run);
  constexpr int kMaxAttempts = 1000;
  for (int attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    const fs::path folder =
        session_folder / (attempt == 1 ? base : base + "-" + std::to_string(attempt));
    std::error_code ec;
    // create_directory is mkdir(2): exactly one creator succeeds. false without an error: the
    // name exists as a folder (or a link to one), which is someone else's: try the next name.
    if (fs::create_directory(folder, ec)) return folder;
    if (ec && ec != std::errc::file_exists) {
      return Internal("cannot create the run folder", folder, ec.message());
    }
  }
  return Internal("cannot create a run folder", session_folder / (base + "-*"),
                  std::to_string(kMaxAttempts) + " names are taken");
}

std::FILE* CreateExclusive(const fs::path& path) {
  return std::fopen(path.c_str(), "wx");  // O_CREAT | O_EXCL: never an existing file
}

}  // namespace

StatusOr<std::string> MakeRunFolder(const std::string& data_dir, const std::string& session_id,
                                    uint32_t run, int64_t wall_time_ns) {
  StatusOr<fs::path> session_folder = SessionFolder(data_dir, session_id);
  if (!session_folder.ok()) return session_folder.status();
  StatusOr<fs::path> run_folder = NewRunFolder(*session_folder, run, wall_time_ns);
  if (!run_folder.ok()) return run_folder.status();
  return run_folder->string();
}

std::optional<uint32_t> RunOfFolderName(const std::string& name) {
  // <start>-run-<n>[-<k>]; <start> is a UTC stamp (or "unknown-time"); older servers: run-<n>.
  auto digits = [&name](std::size_t from, std::size_t to) {
    if (from >= to) return false;
    for (std::size_t i = from; i < to; ++i) {
      if (name[i] < '0' || name[i] > '9') return false;
    }
    return true;
  };
  std::size_t begin = std::string::npos;
  if (name.rfind("run-", 0) == 0) begin = 4;
  if (const std::size_t at = name.rfind("-run-"); at != std::string::npos) begin = at + 5;
  if (begin == std::string::npos) return std::nullopt;
  const std::size_t dash = name.find('-', begin);
  const std::size_t end = dash == std::string::npos ? name.size() : dash;
  if (!digits(begin, end) || (dash != std::string::npos && !digits(dash + 1, name.size()))) {
    return std::nullopt;
  }
  if (end - begin > 10) return std::nullopt;
  const uint64_t run = std::stoull(name.substr(begin, end - begin));
  if (run > UINT32_MAX) return std::nullopt;
  return static_cast<uint32_t>(run);
}

uint32_t HighestRecordedRun(const std::string& data_dir) {
  uint32_t highest = 0;
  if (data_dir.empty()) return highest;
  std::error_code ec;
  if (!fs::exists(data_dir, ec)) return highest;
  auto unreadable = [](const fs::path& path, const std::error_code& why) {
    spdlog::warn("cannot read {} for its run numbers: {}", path.string(), why.message());
  };
  fs::directory_iterator sessions(data_dir, ec);
  if (ec) {
    unreadable(data_dir, ec);
    return highest;
  }
  for (const fs::directory_entry& session : sessions) {
    // A session folder that is a link is refused by Open, so it holds no run of this server.
    if (!session.is_directory(ec) || session.is_symlink(ec)) continue;
    fs::directory_iterator runs(session.path(), ec);
    if (ec) {
      unreadable(session.path(), ec);
      continue;
    }
    for (const fs::directory_entry& run : runs) {
      if (std::optional<uint32_t> n = RunOfFolderName(run.path().filename().string())) {
        highest = std::max(highest, *n);
      }
    }
  }
  return highest;
}

StatusOr<RecordedRun> ReadRecordedRun(const std::string& folder) {
  const fs::path path = fs::path(folder) / "session.yaml";
  auto bad = [&](const std::string& why) {
    return InvalidArgumentError("run folder " + folder + ": session.yaml " + why);
  };
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return bad("is missing");
  try {
    const YAML::Node y = YAML::LoadFile(path.string());
    RecordedRun r;
    r.folder = folder;
    r.session_id = y["session_id"].as<std::string>();
    r.run = y["run"].as<uint32_t>();
    if (y["restored_from_run"]) r.restored_from_run = y["restored_from_run"].as<uint32_t>();
    r.mission_name = y["mission"].as<std::string>();
    r.mission_file = y["mission_file"].as<std::string>();
    r.model = y["model"].as<std::string>();
    const std::string mode = y["clock_mode"].as<std::string>();
    bool known = false;
    for (ClockMode m : {ClockMode::kRealTime, ClockMode::kAsFastAsPossible, ClockMode::kLockstep}) {
      if (mode == ClockModeName(m)) {
        r.clock_mode = m;
        known = true;
      }
    }
    if (!known) return bad("has an unknown clock_mode '" + mode + "'");
    r.time_scale = y["time_scale"].as<double>();
    r.stream_rate_hz = y["stream_rate_hz"].as<double>();
    r.created_wall_time_ns = y["created_wall_time_ns"].as<int64_t>();
    r.started_wall_time_ns = y["started_wall_time_ns"].as<int64_t>();
    if (y["owner"]) r.owner = y["owner"].as<std::string>();
    return r;
  } catch (const YAML::Exception& e) {
    return bad(std::string("cannot be read: ") + e.what());
  }
}

namespace {

// The session folders of data_dir (real folders, no links), then their run folders.
template <typename Visit>
void ForEachRunFolder(const std::string& data_dir, Visit visit) {
  std::error_code ec;
  if (data_dir.empty() || !fs::exists(data_dir, ec)) return;
  fs::directory_iterator sessions(data_dir, ec);
  if (ec) return;
  for (const fs::directory_entry& session : sessions) {
    if (!session.is_directory(ec) || session.is_symlink(ec)) continue;
    fs::directory_iterator runs(session.path(), ec);
    if (ec) continue;
    for (const fs::directory_entry& run : runs) {
      if (!run.is_directory(ec) || run.is_symlink(ec)) continue;
      if (std::optional<uint32_t> n = RunOfFolderName(run.path().filename().string())) {
        visit(session.path().filename().string(), *n, run.path());
      }
    }
  }
}

std::string ReadWhole(const fs::path& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text;
}

}  // namespace

StatusOr<RecordedRun> FindRecordedRun(const std::string& data_dir, uint32_t run) {
  std::optional<fs::path> found;
  ForEachRunFolder(data_dir, [&](const std::string&, uint32_t n, const fs::path& folder) {
    // "-run-7" before "-run-7-2" (a second server's, by name order): the first made.
    if (n == run && (!found || folder.filename() < found->filename())) found = folder;
  });
  if (!found) {
    return NotFoundError("no recording of run " + std::to_string(run) +
                         " in the data directory (a run folder <session>/<start>-run-" +
                         std::to_string(run) + ")");
  }
  return ReadRecordedRun(found->string());
}

Status AppendEndedRun(const std::string& data_dir, uint32_t run, const std::string& session_id,
                      const std::string& why) {
  const fs::path path = fs::path(data_dir) / kEndedRunsFile;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (fd < 0) return Internal("cannot open", path, std::strerror(errno));
  std::string line = std::to_string(run) + " " + session_id + " " + why;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  line += '\n';
  // One write(2) with O_APPEND: whole lines, also with two servers on one data directory.
  const ssize_t n = ::write(fd, line.data(), line.size());
  const int write_errno = errno;
  const bool synced = n == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  const int sync_errno = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(line.size())) {
    return Internal("cannot write", path, n < 0 ? std::strerror(write_errno) : "short write");
  }
  if (!synced) return Internal("cannot fsync", path, std::strerror(sync_errno));
  return OkStatus();
}

std::vector<OfferedRun> OfferedRuns(const std::string& data_dir) {
  std::vector<OfferedRun> offers;
  if (data_dir.empty()) return offers;
  std::set<uint32_t> ended;
  {
    std::ifstream in(fs::path(data_dir) / kEndedRunsFile);
    std::string line;
    while (std::getline(in, line)) {
      // A line cut short by a kill has no newline: its run number may be cut too, and is not
      // trusted (the run is then offered, which RESTORE or DELETE settles).
      if (in.eof()) break;
      try {
        ended.insert(static_cast<uint32_t>(std::stoul(line)));
      } catch (const std::exception&) {
      }
    }
  }
  std::map<std::string, std::pair<uint32_t, fs::path>> newest;
  ForEachRunFolder(data_dir, [&](const std::string& id, uint32_t n, const fs::path& folder) {
    auto it = newest.find(id);
    if (it == newest.end() || n > it->second.first) newest[id] = {n, folder};
  });
  for (const auto& [id, run] : newest) {
    if (ended.count(run.first)) continue;
    const fs::path checkpoint = run.second / "checkpoint.txt";
    std::error_code ec;
    if (!fs::is_regular_file(checkpoint, ec)) continue;
    StatusOr<RecordedRun> recorded = ReadRecordedRun(run.second.string());
    if (!recorded.ok()) {
      spdlog::warn("not offered: {}", recorded.status().message());
      continue;
    }
    OfferedRun offer;
    bool read = false;
    offer.checkpoint = ReadWhole(checkpoint, &read);
    StatusOr<sim::SimulationState> state = sim::DecodeCheckpoint(offer.checkpoint);
    if (!read || !state.ok()) {
      spdlog::warn("not offered: {}: {}", checkpoint.string(),
                   read ? state.status().message() : "cannot be read");
      continue;
    }
    offer.recorded = std::move(recorded).value();
    offer.sim_time_s = state->t_s;
    offers.push_back(std::move(offer));
  }
  return offers;
}

namespace {

// The fields of one events.csv row: Quoted()'s fields unquoted (a doubled quote is one quote),
// the others as they are. False if a quoted field is not closed or is followed by anything but
// a comma.
bool SplitCsvRow(const std::string& line, std::vector<std::string>* fields) {
  fields->clear();
  std::size_t i = 0;
  while (true) {
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      while (true) {
        if (i >= line.size()) return false;  // no closing quote
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      if (i < line.size() && line[i] != ',') return false;
    } else {
      const std::size_t comma = line.find(',', i);
      const std::size_t end = comma == std::string::npos ? line.size() : comma;
      field = line.substr(i, end - i);
      i = end;
    }
    fields->push_back(std::move(field));
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

}  // namespace

RecordedEvents ReadEventsCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(FormatInputError(path, 0, "", "cannot read the file"));
  std::string line;
  if (!std::getline(in, line)) throw InputError(FormatInputError(path, 1, "", "empty file"));
  if (line != kEventsCsvHeader) {
    throw InputError(FormatInputError(path, 1, "",
                                      "not a recording's events.csv (expected the header '" +
                                          std::string(kEventsCsvHeader) + "')"));
  }
  std::vector<std::string> header;
  SplitCsvRow(line, &header);
  RecordedEvents out;
  std::vector<std::string> f;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (in.eof()) {  // getline stopped at the end of the file, not at a '\n'
      out.warnings.push_back(FormatInputError(
          path, line_number, "",
          "the last line has no end of line: a row cut short (the writer was stopped while "
          "writing); dropped"));
      break;
    }
    if (!SplitCsvRow(line, &f)) {
      throw InputError(FormatInputError(path, line_number, "", "a quoted field is not closed"));
    }
    if (f.size() != header.size()) {
      throw InputError(FormatInputError(path, line_number, "",
                                        "expected " + std::to_string(header.size()) +
                                            " fields, got " + std::to_string(f.size())));
    }
    auto bad = [&](std::size_t i, const char* what) {
      return InputError(
          FormatInputError(path, line_number, header[i], what + (": '" + f[i] + "'")));
    };
    auto real = [&](std::size_t i) {
      char* end = nullptr;
      const double v = std::strtod(f[i].c_str(), &end);
      if (f[i].empty() || *end != '\0') throw bad(i, "not a number");
      return v;
    };
    auto integer = [&](std::size_t i, bool is_signed) {
      char* end = nullptr;
      errno = 0;
      const long long v = is_signed ? std::strtoll(f[i].c_str(), &end, 10)
                                    : static_cast<long long>(std::strtoull(f[i].c_str(), &end, 10));
      if (f[i].empty() || *end != '\0' || errno == ERANGE || (!is_signed && f[i][0] == '-')) {
        throw bad(i, "not an integer");
      }
      return v;
    };
    RecordedEvent e;
    e.seq = static_cast<uint64_t>(integer(0, false));
    e.sim_time_s = real(1);
    e.wall_time_ns = static_cast<int64_t>(integer(2, true));
    e.name = f[3];
    e.kind = f[4];
    if (e.kind.empty()) throw bad(4, "no event kind");
    e.parachute = f[5];
    e.altitude_m = real(6);
    e.airspeed_m_s = real(7);
    e.load_factor_g = real(8);
    e.riser_force_N = real(9);
    e.message = f[10];
    out.events.push_back(std::move(e));
  }
  return out;
}

Recorder::~Recorder() { Close(); }

Status Recorder::WriteError(const char* file, int error_number) const {
  return InternalError("cannot write " + (fs::path(folder_) / file).string() + ": " +
                       std::strerror(error_number));
}

Status Recorder::Open(const std::string& data_dir, const Session& session, uint32_t run,
                      int64_t wall_time_ns, const std::string& owner) {
  Close();
  StatusOr<fs::path> session_folder = SessionFolder(data_dir, session.id());
  if (!session_folder.ok()) return session_folder.status();
  StatusOr<fs::path> run_folder = NewRunFolder(*session_folder, run, wall_time_ns);
  if (!run_folder.ok()) return run_folder.status();
  const fs::path& folder = *run_folder;
  folder_ = folder.string();

  std::FILE* info = CreateExclusive(folder / "session.yaml");
  if (!info) return WriteError("session.yaml", errno);
  std::fprintf(info,
               "session_id: %s\nrun: %u\nmission: %s\nmission_file: %s\nmodel: %s\n"
               "clock_mode: %s\ntime_scale: %.17g\nstream_rate_hz: %.17g\n"
               "created_wall_time_ns: %lld\nstarted_wall_time_ns: %lld\nrestored_from_run: %u\n",
               session.id().c_str(), run, YamlQuoted(session.mission().name).c_str(),
               YamlQuoted(session.mission().source_path).c_str(), session.settings().model.c_str(),
               ClockModeName(session.settings().clock_mode), session.settings().time_scale,
               session.settings().stream_rate_hz,
               static_cast<long long>(session.created_wall_time_ns()),
               static_cast<long long>(wall_time_ns), session.restored_from_run());
  if (!owner.empty()) std::fprintf(info, "owner: %s\n", YamlQuoted(owner).c_str());
  const bool info_failed = std::ferror(info) != 0;
  const int info_errno = errno;
  if (std::fclose(info) != 0 || info_failed) {
    return WriteError("session.yaml", info_failed ? info_errno : errno);
  }

  // O_EXCL as "wx" below: never an existing file.
  state_fd_ = ::open((folder / "state.csv").c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (state_fd_ < 0) return WriteError("state.csv", errno);
  events_ = CreateExclusive(folder / "events.csv");
  if (!events_) {
    const int why = errno;
    Close();
    return WriteError("events.csv", why);
  }
  std::setvbuf(events_, nullptr, _IOFBF, std::size_t{64} << 10);
  // The columns of `parasim run --out` for this session's mission and model.
  writer_ = std::make_unique<sim::CsvWriter>(
      state_fd_, session.parachute_names(), session.model_kind() == sim::ModelKind::kSm2,
      session.mission().environment.earth.model != mission::EarthModel::kFlat);
  std::fputs(kEventsCsvHeader, events_);
  std::fputc('\n', events_);
  return Flush();
}

Status Recorder::WriteSample(const sim::Sample& sample) {
  if (!writer_) return OkStatus();
  if (!writer_->Write(sample)) {
    state_failed_ = true;
    return WriteError("state.csv", writer_->error());
  }
  if (++rows_since_flush_ >= kFlushRows || std::chrono::steady_clock::now() - last_flush_ >=
                                               std::chrono::milliseconds(kFlushInterval_ms)) {
    return Flush();
  }
  return OkStatus();
}

Status Recorder::WriteEvent(const SessionEvent& e, int64_t wall_time_ns) {
  if (!events_) return OkStatus();
  std::fprintf(events_, "%llu,%.6f,%lld,%s,%s,%s,%.9g,%.9g,%.9g,%.9g,%s\n",
               static_cast<unsigned long long>(e.seq), e.sim_time_s,
               static_cast<long long>(wall_time_ns), Quoted(e.name).c_str(), EventKindName(e.kind),
               Quoted(e.parachute_name).c_str(), e.altitude_m, e.airspeed_m_s, e.load_factor_g,
               e.riser_force_N, Quoted(e.message).c_str());
  if (std::ferror(events_)) {
    events_failed_ = true;
    return WriteError("events.csv", errno);
  }
  return Flush();
}

Status Recorder::WriteCheckpoint(const std::string& blob) {
  if (!is_open()) return OkStatus();
  if (Status s = Flush(); !s.ok()) return s;
  const fs::path folder(folder_);
  const fs::path temporary = folder / ".checkpoint.txt.tmp";
  const fs::path final_path = folder / "checkpoint.txt";
  auto failed = [&](const char* what, const fs::path& path, int why) {
    return InternalError(std::string("cannot ") + what + " " + path.string() + ": " +
                         std::strerror(why));
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return failed("create", temporary, errno);
  size_t done = 0;
  while (done < blob.size()) {
    const ssize_t n = ::write(fd, blob.data() + done, blob.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int why = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(temporary.c_str());
      return failed("write", temporary, why);
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int why = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    return failed("fsync", temporary, why);
  }
  if (::close(fd) != 0) return failed("close", temporary, errno);
  if (::rename(temporary.c_str(), final_path.c_str()) != 0) {
    return failed("rename to checkpoint.txt", temporary, errno);
  }
  // The rename itself on the disk: the folder's entry.
  if (const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return OkStatus();
}

Status Recorder::Flush() {
  last_flush_ = std::chrono::steady_clock::now();
  rows_since_flush_ = 0;
  if (writer_ && !writer_->Flush()) {
    state_failed_ = true;
    return WriteError("state.csv", writer_->error());
  }
  if (events_) {
    if (std::fflush(events_) != 0 || std::ferror(events_)) {
      events_failed_ = true;
      return WriteError("events.csv", errno);
    }
    events_flushed_bytes_ = std::ftell(events_);
  }
  return OkStatus();
}

void Recorder::Close() {
  if (Status s = Finish(); !s.ok()) spdlog::warn("recording {}: {}", folder_, s.message());
}

Status Recorder::Finish() {
  Status first;
  // A short write may have left part of a row: back to the last whole one.
  auto cut_back = [this](const char* name, std::uintmax_t good_bytes) {
    std::error_code ec;
    fs::resize_file(fs::path(folder_) / name, good_bytes, ec);
  };
  if (state_fd_ >= 0) {
    bool failed = state_failed_;
    int why = 0;
    if (writer_ && !writer_->Flush()) {
      failed = true;
      why = writer_->error();
    } else if (::fsync(state_fd_) != 0) {  // on disk, not only in the page cache
      failed = true;
      why = errno;
    }
    const std::uintmax_t good_bytes = writer_ ? writer_->whole_row_bytes() : 0;
    writer_.reset();
    if (::close(state_fd_) != 0 && why == 0) why = errno;
    state_fd_ = -1;
    if (why != 0) first = WriteError("state.csv", why);
    if (failed) cut_back("state.csv", good_bytes);
    state_failed_ = false;
  }
  if (events_) {
    const bool failed =
        std::fflush(events_) != 0 || std::ferror(events_) != 0 || ::fsync(fileno(events_)) != 0;
    const int why = errno;
    const bool close_failed = std::fclose(events_) != 0;
    events_ = nullptr;
    if ((failed || close_failed) && first.ok()) {
      first = WriteError("events.csv", failed ? why : errno);
    }
    if (events_failed_ || failed) {
      cut_back("events.csv", static_cast<std::uintmax_t>(events_flushed_bytes_));
    }
    events_failed_ = false;
    events_flushed_bytes_ = 0;
  }
  return first;
}

}  // namespace parasim::session
