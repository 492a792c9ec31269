#include "sim/results.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <sstream>

#include "common/error.h"
#include "common/number_format.h"
#include "common/text_file.h"

namespace parasim::sim {

const char* CanopyStatusName(physics::CanopyStatus status) {
  switch (status) {
    case physics::CanopyStatus::kStowed:
      return "stowed";
    case physics::CanopyStatus::kInflating:
      return "inflating";
    case physics::CanopyStatus::kOpen:
      return "open";
    case physics::CanopyStatus::kReleased:
      return "released";
  }
  return "?";
}

const char* EventKindName(EventKind kind) {
  switch (kind) {
    case EventKind::kTimeline:
      return "timeline";
    case EventKind::kCommand:
      return "command";
    case EventKind::kTouchdown:
      return "touchdown";
    case EventKind::kAnomaly:
      return "anomaly";
    case EventKind::kDeployed:
      return "deployed";
    case EventKind::kLineStretch:
      return "line_stretch";
    case EventKind::kInflated:
      return "inflated";
    case EventKind::kDisreefed:
      return "disreefed";
    case EventKind::kReleased:
      return "released";
    case EventKind::kBridleCut:
      return "bridle_cut";
    case EventKind::kPeakLoad:
      return "peak_load";
  }
  return "?";
}

bool IsRunLogKind(EventKind kind) {
  return kind == EventKind::kTimeline || kind == EventKind::kCommand ||
         kind == EventKind::kTouchdown || kind == EventKind::kAnomaly;
}

void Peaks::Update(const Sample& s) {
  auto update = [&s](Peak* peak, double value) {
    if (value > peak->value) *peak = Peak{value, s.time_s, s.altitude_m};
  };
  update(&load_factor_g, s.load_factor_g);
  riser_force_N.resize(s.parachutes.size());
  canopy_force_N.resize(s.parachutes.size());
  for (size_t i = 0; i < s.parachutes.size(); ++i) {
    update(&riser_force_N[i], s.parachutes[i].riser_force_N);
    update(&canopy_force_N[i], s.parachutes[i].canopy_force_N);
  }
}

std::vector<std::string> CsvWriter::ColumnNames(const std::vector<std::string>& names,
                                                bool canopy_attitude, bool geodetic) {
  std::vector<std::string> columns;
  for (const NumberColumn<Sample>& c : kPayloadColumns) columns.push_back(c.name);
  for (const std::string& n : names) {
    columns.push_back(n + ".status");
    columns.push_back(n + ".stage");
    for (const NumberColumn<ParachuteSample>& c : kParachuteLoadColumns) {
      columns.push_back(n + "." + c.name);
    }
  }
  if (canopy_attitude) {
    for (const std::string& n : names) {
      for (const NumberColumn<ParachuteSample>& c : kCanopyColumns) {
        columns.push_back(n + "." + c.name);
      }
    }
  }
  if (geodetic) {
    columns.push_back("latitude_deg");
    columns.push_back("longitude_deg");
  }
  return columns;
}

static_assert(alignof(CsvWriter) == CsvWriter::kCacheLinePairBytes &&
                  sizeof(CsvWriter) % CsvWriter::kCacheLinePairBytes == 0,
              "the per-row state shares its cache lines with nothing after the writer");

CsvWriter::CsvWriter(int fd, const std::vector<std::string>& parachute_names, bool canopy_attitude,
                     bool geodetic, std::size_t buffer_bytes)
    : fd_(fd),
      parachute_count_(parachute_names.size()),
      canopy_attitude_(canopy_attitude),
      geodetic_(geodetic) {
  const std::vector<std::string> columns = ColumnNames(parachute_names, canopy_attitude, geodetic);
  std::size_t header_bytes = 0;
  for (const std::string& c : columns) header_bytes += c.size() + 1;
  // A number is at most 24 characters and its comma; a status at most 9 ("inflating"), a stage
  // an int's 11. The room lets the last number's formatting write its scratch.
  static_assert(kCellCopyBytes >= kShortestDoubleMaxChars && kCellCopyBytes <= kShortestDoubleRoom);
  max_row_bytes_ = columns.size() * (kShortestDoubleMaxChars + 1) + kShortestDoubleRoom;
  // Three rows at least: the row written at the start after a flush never reaches the one before
  // it, at the end, whose texts it may copy.
  capacity_ = std::max({buffer_bytes, 3 * max_row_bytes_, header_bytes + max_row_bytes_});
  // Not zeroed: only the pages that rows reach are touched (a recording flushes often).
  buffer_.reset(new char[capacity_]);
  cells_.resize(columns.size() - 2 * parachute_count_);  // all but status and stage
  numbers_.resize(cells_.size());
  statuses_.resize(parachute_count_);
  stages_.resize(parachute_count_);
  char* out = buffer_.get();
  for (const std::string& c : columns) {
    std::memcpy(out, c.data(), c.size());
    out += c.size();
    *out++ = ',';
  }
  out[-1] = '\n';
  used_ = static_cast<std::size_t>(out - buffer_.get());
}

CsvWriter::~CsvWriter() { Flush(); }

char* CsvWriter::PutNumber(char* out, double value, Cell& cell) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  if (bits != cell.bits) {
    cell.bits = bits;
    cell.length = static_cast<std::size_t>(FormatShortest(out, value) - out);
  } else {
    // The same bits: the same text, copied whole (a fixed-size copy is a few moves). Rows are
    // longer than kCellCopyBytes, so the text a row back and `out` never overlap.
    std::memcpy(out, cell.text, kCellCopyBytes);
  }
  cell.text = out;
  out += cell.length;
  *out++ = ',';
  return out;
}

void CsvWriter::Gather(const Sample& s, double* numbers, physics::CanopyStatus* statuses,
                       int* stages) const {
  // Unrolled, the tables' members fold into plain loads; as a loop each reads its member's
  // offset from the table first (callgrind of --out's run: 18.9 M instructions in Gather as a
  // loop, 10.0 M unrolled, 8.4 M for the field-by-field lists before the tables).
#pragma GCC unroll 32
  for (const NumberColumn<Sample>& c : kPayloadColumns) *numbers++ = s.*c.member;
  for (std::size_t i = 0; i < parachute_count_; ++i) {
    const ParachuteSample& p = s.parachutes[i];
    statuses[i] = p.status;
    stages[i] = p.stage;
#pragma GCC unroll 8
    for (const NumberColumn<ParachuteSample>& c : kParachuteLoadColumns) *numbers++ = p.*c.member;
  }
  if (canopy_attitude_) {
    for (std::size_t i = 0; i < parachute_count_; ++i) {
      const ParachuteSample& p = s.parachutes[i];
#pragma GCC unroll 8
      for (const NumberColumn<ParachuteSample>& c : kCanopyColumns) *numbers++ = p.*c.member;
    }
  }
  if (geodetic_) {
    *numbers++ = s.latitude_deg;
    *numbers++ = s.longitude_deg;
  }
}

bool CsvWriter::Write(const Sample& s) {
  Gather(s, numbers_.data(), statuses_.data(), stages_.data());
  return WriteRow(numbers_.data(), statuses_.data(), stages_.data());
}

bool CsvWriter::WriteRow(const double* numbers, const physics::CanopyStatus* statuses,
                         const int* stages) {
  if (error_ != 0) return false;
  if (capacity_ - used_ < max_row_bytes_) {
    // Back to the start at the end of the buffer, with the row before at its end: the texts
    // the new row copies from it stay where they are (as Flush does).
    if (!Flush()) return false;
    used_ = flushed_ = 0;
  }
  char* out = buffer_.get() + used_;
  Cell* cell = cells_.data();
  constexpr std::size_t kPayloadNumbers = std::size(kPayloadColumns),
                        kParachuteNumbers = std::size(kParachuteLoadColumns);
  for (std::size_t k = 0; k < kPayloadNumbers; ++k) out = PutNumber(out, *numbers++, *cell++);
  for (std::size_t i = 0; i < parachute_count_; ++i) {
    for (const char* status = CanopyStatusName(statuses[i]); *status != '\0';) *out++ = *status++;
    *out++ = ',';
    out = std::to_chars(out, out + 11, stages[i]).ptr;
    *out++ = ',';
    for (std::size_t k = 0; k < kParachuteNumbers; ++k) out = PutNumber(out, *numbers++, *cell++);
  }
  for (Cell* const end = cells_.data() + cells_.size(); cell != end;) {  // SM2's, geodetic
    out = PutNumber(out, *numbers++, *cell++);
  }
  out[-1] = '\n';
  used_ = static_cast<std::size_t>(out - buffer_.get());
  return true;
}

bool CsvWriter::Flush() {
  if (error_ != 0) return false;
  if (flushed_ == used_) return true;
  const bool written = WriteOut(buffer_.get() + flushed_, used_ - flushed_);
  flushed_ = used_;
  // Back to the start once the last row lies wholly past the room of a row at the start: the
  // texts the next row may copy from it stay where they are, and a writer that is flushed
  // every few rows (a recording) keeps to the first pages of its buffer. Each page a process
  // touches first costs a page fault; 500 recordings starting together walking through 256 KiB
  // each took a fifth of the server's CPU in their first seconds (bench/README.md).
  if (written && used_ >= 2 * max_row_bytes_) used_ = flushed_ = 0;
  return written;
}

bool CsvWriter::WriteOut(const char* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    error_ = n < 0 ? errno : EIO;  // 0 bytes of a nonzero count: no progress, and no reason
    // The file ends after `done` bytes of these rows (those before them were all whole): its
    // last whole row ends at their last newline, if any.
    if (const void* newline = done > 0 ? memrchr(data, '\n', done) : nullptr) {
      whole_row_bytes_ += static_cast<std::uint64_t>(static_cast<const char*>(newline) - data) + 1;
    }
    return false;
  }
  whole_row_bytes_ += size;
  return true;
}

TimeHistory ReadTimeHistoryCsv(const std::string& path) {
  // A regular file of bounded size only: a FIFO or a device would block or never end.
  std::istringstream in(ReadRegularTextFile(path, kMaxTimeHistoryFileBytes, "time history"));
  std::string line;
  if (!std::getline(in, line)) throw InputError(FormatInputError(path, 1, "", "empty file"));
  std::vector<std::string> header;
  {
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) header.push_back(cell);
  }
  TimeHistory history;
  // A round Earth's run ends with latitude_deg, longitude_deg.
  constexpr size_t kPayloadNumbers = std::size(kPayloadColumns);
  constexpr size_t kPerParachute = 2 + std::size(kParachuteLoadColumns);  // status, stage
  const bool geodetic = header.size() >= kPayloadNumbers + 2 &&
                        header[header.size() - 2] == "latitude_deg" &&
                        header.back() == "longitude_deg";
  const size_t blocks_end = geodetic ? header.size() - 2 : header.size();
  size_t first_extra = blocks_end;
  for (size_t i = kPayloadNumbers; i < blocks_end; i += kPerParachute) {
    const std::string& c = header[i];
    const size_t dot = c.rfind('.');
    if (dot != std::string::npos &&
        c.compare(dot + 1, std::string::npos, kCanopyColumns[0].name) == 0 &&
        !history.parachute_names.empty()) {
      first_extra = i;  // SM2's canopy columns follow the parachute blocks
      break;
    }
    if (dot == std::string::npos || c.substr(dot) != ".status") {
      throw InputError(FormatInputError(path, 1, c, "expected <parachute>.status here"));
    }
    history.parachute_names.push_back(c.substr(0, dot));
  }
  const bool canopy_attitude = first_extra < blocks_end;
  if (header != CsvWriter::ColumnNames(history.parachute_names, canopy_attitude, geodetic)) {
    throw InputError(FormatInputError(
        path, 1, "", "not a parasim time history (the columns of `parasim run --out`)"));
  }
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    if (in.eof()) {  // getline stopped at the end of the file, not at a '\n'
      history.warnings.push_back(FormatInputError(
          path, line_number, "",
          "the last line has no end of line: a row cut short (the writer was stopped while "
          "writing); dropped"));
      break;
    }
    std::stringstream cells(line);
    std::string cell;
    std::vector<std::string> fields;
    while (std::getline(cells, cell, ',')) fields.push_back(cell);
    if (fields.size() != header.size()) {
      throw InputError(FormatInputError(path, line_number, "",
                                        "expected " + std::to_string(header.size()) +
                                            " fields, got " + std::to_string(fields.size())));
    }
    auto number = [&](size_t i) {
      char* end = nullptr;
      const double v = std::strtod(fields[i].c_str(), &end);
      if (end == fields[i].c_str() || *end != '\0') {
        throw InputError(
            FormatInputError(path, line_number, header[i], "not a number: '" + fields[i] + "'"));
      }
      return v;
    };
    Sample s;
    for (size_t i = 0; i < kPayloadNumbers; ++i) s.*kPayloadColumns[i].member = number(i);
    for (size_t k = 0; k < history.parachute_names.size(); ++k) {
      const size_t base = kPayloadNumbers + kPerParachute * k;
      ParachuteSample p;
      const std::string& status = fields[base];
      p.status = status == "inflating"  ? physics::CanopyStatus::kInflating
                 : status == "open"     ? physics::CanopyStatus::kOpen
                 : status == "released" ? physics::CanopyStatus::kReleased
                                        : physics::CanopyStatus::kStowed;
      p.stage = static_cast<int>(number(base + 1));
      for (size_t i = 0; i < std::size(kParachuteLoadColumns); ++i) {
        p.*kParachuteLoadColumns[i].member = number(base + 2 + i);
      }
      if (canopy_attitude) {
        const size_t extra = first_extra + std::size(kCanopyColumns) * k;
        p.has_canopy_attitude = true;
        for (size_t i = 0; i < std::size(kCanopyColumns); ++i) {
          p.*kCanopyColumns[i].member = number(extra + i);
        }
      }
      s.parachutes.push_back(p);
    }
    if (geodetic) {
      s.has_geodetic = true;
      s.latitude_deg = number(header.size() - 2);
      s.longitude_deg = number(header.size() - 1);
    }
    history.samples.push_back(s);
  }
  return history;
}

void PrintEventTable(std::ostream& os, const std::vector<EventRecord>& events) {
  os << "Events\n";
  os << std::left << std::setw(26) << "  event" << std::right << std::setw(10) << "time s"
     << std::setw(12) << "altitude m" << std::setw(13) << "airspeed m/s" << std::setw(10)
     << "load g" << std::setw(14) << "riser kN"
     << "  actions\n";
  for (const EventRecord& e : events) {
    if (!IsRunLogKind(e.kind)) continue;
    os << "  " << std::left << std::setw(24) << e.name << std::right << std::fixed
       << std::setprecision(2) << std::setw(10) << e.time_s << std::setprecision(1) << std::setw(12)
       << e.altitude_m << std::setw(13) << e.airspeed_m_s << std::setprecision(2) << std::setw(10)
       << e.load_factor_g << std::setw(14) << e.riser_force_N / 1000 << "  " << e.what << "\n";
  }
  os.unsetf(std::ios::floatfield);
}

void PrintPeaks(std::ostream& os, const Peaks& peaks, const std::vector<std::string>& names) {
  os << "Peaks\n" << std::fixed;
  os << "  load factor     " << std::setprecision(2) << std::setw(9) << peaks.load_factor_g.value
     << " g   at t = " << std::setprecision(2) << peaks.load_factor_g.time_s
     << " s, h = " << std::setprecision(0) << peaks.load_factor_g.altitude_m << " m\n";
  for (size_t i = 0; i < names.size() && i < peaks.riser_force_N.size(); ++i) {
    os << "  " << std::left << std::setw(10) << names[i] << std::right << " riser  "
       << std::setprecision(1) << std::setw(8) << peaks.riser_force_N[i].value / 1000
       << " kN  at t = " << std::setprecision(2) << peaks.riser_force_N[i].time_s << " s;  canopy "
       << std::setprecision(1) << std::setw(8) << peaks.canopy_force_N[i].value / 1000
       << " kN  at t = " << std::setprecision(2) << peaks.canopy_force_N[i].time_s << " s\n";
  }
  os.unsetf(std::ios::floatfield);
}

}  // namespace parasim::sim
