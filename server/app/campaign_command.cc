#include "app/campaign_command.h"

#include <fcntl.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "app/progress.h"
#include "campaign/campaign.h"
#include "campaign/campaign_run.h"
#include "campaign/hdf5_table.h"
#include "campaign/random.h"
#include "campaign/statistics.h"
#include "common/error.h"
#include "common/number_format.h"
#include "common/text_file.h"
#include "mission/mission_loader.h"
#include "sim/descent_model.h"
#include "sim/results.h"
#include "sim/simulation.h"

namespace parasim::app {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using campaign::ColumnsOf;
using campaign::HeaderOf;
using campaign::OutcomeColumns;
using campaign::RowOf;
using campaign::RunOutcome;
using campaign::SeedText;

// Runs one sampled mission to the ground (or to its end) and fills `out` (campaign_run.h, which
// a campaign session of the server runs too); with only_fd, its time history goes there.
void RunOne(const campaign::PreparedCampaign& prepared, long index, int only_fd, RunOutcome* out) {
  std::unique_ptr<sim::CsvWriter> writer;
  std::function<void(const sim::Sample&)> on_sample;
  if (only_fd >= 0) {
    on_sample = [&](const sim::Sample& s) {
      if (!writer) {
        writer = std::make_unique<sim::CsvWriter>(only_fd, prepared.columns.parachutes,
                                                  prepared.model == sim::ModelKind::kSm2);
      }
      writer->Write(s);
    };
  }
  campaign::CampaignRun run(prepared, index, on_sample);
  run.RunToEnd();
  if (writer && !writer->Flush()) run.Fail("cannot write the run's time history");
  *out = run.outcome();
}

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

// The cells of one runs.csv line: commas separate, a quoted cell may hold commas and "".
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

// One line of a runs.csv written for this campaign into `r` (`where` names it in messages):
// the cells the header has, a run of the campaign with the campaign's seed, numbers or empty.
bool ParseRow(const std::string& line, const campaign::Campaign& campaign,
              const OutcomeColumns& columns, const std::string& where, RunOutcome* r,
              std::string* error) {
  const std::size_t inputs = campaign.dispersions.size(), outcomes = columns.names.size();
  const std::vector<std::string> cells = SplitCsvLine(line);
  if (cells.size() != 4 + inputs + outcomes) {
    *error = where + std::to_string(cells.size()) + " cells, the header has " +
             std::to_string(4 + inputs + outcomes);
    return false;
  }
  char* end = nullptr;
  const long run = std::strtol(cells[0].c_str(), &end, 10);
  if (cells[0].empty() || *end != '\0' || run < 0 || run >= campaign.runs) {
    *error =
        where + "run '" + cells[0] + "' is not one of 0 to " + std::to_string(campaign.runs - 1);
    return false;
  }
  const std::string seed = SeedText(campaign, run);
  if (cells[1] != seed) {
    *error = where + "run " + cells[0] + " has seed " + cells[1] + ", the campaign's is " + seed +
             " (another master seed?)";
    return false;
  }
  r->run = run;
  r->status = cells[2];
  r->anomalies = std::atoi(cells[3].c_str());
  r->inputs.clear();
  r->outcomes.clear();
  for (std::size_t c = 4; c < cells.size(); ++c) {
    double v = kNaN;
    if (!cells[c].empty()) {
      v = std::strtod(cells[c].c_str(), &end);
      if (*end != '\0') {
        *error = where + "'" + cells[c] + "' is not a number";
        return false;
      }
    }
    (c < 4 + inputs ? r->inputs : r->outcomes).push_back(v);
  }
  return true;
}

// The rows of the shards' runs.csv files (--merge), into `results` by run: every run of the
// campaign exactly once, each shard written for this campaign (the same columns and seeds).
bool ReadShards(const std::vector<std::string>& dirs, const campaign::Campaign& campaign,
                const OutcomeColumns& columns, std::vector<RunOutcome>* results,
                std::string* error) {
  const std::string header = HeaderOf(campaign, columns);
  std::vector<bool> seen(results->size(), false);
  for (const std::string& dir : dirs) {
    const std::string path = (fs::path(dir) / "runs.csv").string();
    std::string text;
    try {
      text = ReadRegularTextFile(path, kMaxTimeHistoryFileBytes, "shard's runs.csv");
    } catch (const InputError& e) {
      *error = e.what();
      return false;
    }
    std::istringstream lines(text);
    std::string line;
    std::getline(lines, line);
    if (line != header) {
      *error = path + ":1: not a shard of " + campaign.file + " (its columns differ)";
      return false;
    }
    for (int number = 2; std::getline(lines, line); ++number) {
      RunOutcome r;
      if (!ParseRow(line, campaign, columns, path + ":" + std::to_string(number) + ": ", &r,
                    error)) {
        return false;
      }
      if (seen[static_cast<std::size_t>(r.run)]) {
        *error = path + ":" + std::to_string(number) + ": run " + std::to_string(r.run) +
                 " is in more than one shard";
        return false;
      }
      seen[static_cast<std::size_t>(r.run)] = true;
      (*results)[static_cast<std::size_t>(r.run)] = std::move(r);
    }
  }
  for (std::size_t run = 0; run < seen.size(); ++run) {
    if (!seen[run]) {
      *error = "run " + std::to_string(run) + " is in none of the shards given to --merge";
      return false;
    }
  }
  return true;
}

// The journal of an interrupted campaign (runs.partial.csv in --out: the rows of the runs
// finished, in the order they finished) into `results` and `finished`, by the position of each
// run in `indices`. Only whole lines count: the last one may have been cut by the interruption.
bool ReadJournal(const std::string& path, const campaign::Campaign& campaign,
                 const OutcomeColumns& columns, const std::vector<long>& indices,
                 std::vector<RunOutcome>* results, std::vector<char>* finished, long* resumed,
                 std::string* error) {
  std::string text;
  try {
    text = ReadRegularTextFile(path, kMaxTimeHistoryFileBytes, "campaign journal");
  } catch (const InputError& e) {
    *error = e.what();
    return false;
  }
  text.resize(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
  std::map<long, std::size_t> position;
  for (std::size_t k = 0; k < indices.size(); ++k) position[indices[k]] = k;
  std::istringstream lines(text);
  std::string line;
  if (!std::getline(lines, line)) return true;  // cut before its header: nothing finished
  if (line != HeaderOf(campaign, columns)) {
    *error = path +
             ":1: the journal of another campaign (its columns differ): remove it, or "
             "give another --out";
    return false;
  }
  for (int number = 2; std::getline(lines, line); ++number) {
    RunOutcome r;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (!ParseRow(line, campaign, columns, where, &r, error)) return false;
    const auto it = position.find(r.run);
    if (it == position.end()) {
      *error = where + "run " + std::to_string(r.run) +
               " is not among the runs asked for (another --shard?)";
      return false;
    }
    if ((*finished)[it->second]) continue;
    (*finished)[it->second] = 1;
    (*results)[it->second] = std::move(r);
    ++*resumed;
  }
  return true;
}

// A whole number from text, all of it (no sign but '-', no spaces, in long's range).
bool WholeNumber(const std::string& text, long* value) {
  if (text.empty() || text.size() > 18) return false;
  char* end = nullptr;
  *value = std::strtol(text.c_str(), &end, 10);
  return *end == '\0' &&
         (std::isdigit(static_cast<unsigned char>(text[0])) || (text[0] == '-' && text.size() > 1));
}

bool EnvironmentName(const std::string& text) {
  if (text.empty() || !(std::isalpha(static_cast<unsigned char>(text[0])) || text[0] == '_')) {
    return false;
  }
  for (char c : text) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

}  // namespace

bool ParseShard(const std::string& text, CampaignOptions* options, std::string* error) {
  const std::size_t slash = text.find('/');
  const std::string k = text.substr(0, slash);
  const std::string n = slash == std::string::npos ? std::string() : text.substr(slash + 1);
  long count = 0;
  if (slash == std::string::npos || !WholeNumber(n, &count) || count < 1) {
    *error = "--shard " + text +
             ": expected K/N with N >= 1, e.g. 3/16, or JOB_COMPLETION_INDEX/16 to read K from "
             "that environment variable";
    return false;
  }
  long index = 0;
  if (EnvironmentName(k)) {
    const char* value = std::getenv(k.c_str());
    if (value == nullptr) {
      *error = "--shard " + text + ": the environment variable " + k +
               " is not set (it holds the shard's index in a job array)";
      return false;
    }
    if (!WholeNumber(value, &index)) {
      *error = "--shard " + text + ": " + k + "='" + std::string(value).substr(0, 40) +
               "' is not a whole number";
      return false;
    }
  } else if (!WholeNumber(k, &index)) {
    *error = "--shard " + text + ": K must be a whole number or an environment variable's name";
    return false;
  }
  options->shard_index = index;
  options->shard_count = count;
  return true;
}

int RunCampaign(const CampaignOptions& options, std::ostream& out, std::ostream& err) {
  campaign::PreparedCampaign prepared;
  try {
    prepared =
        campaign::PrepareCampaign(campaign::LoadCampaign(options.campaign_path), options.model);
    if (!(options.shard_count >= 1 && options.shard_index >= 0 &&
          options.shard_index < options.shard_count)) {
      throw InputError("--shard " + std::to_string(options.shard_index) + "/" +
                       std::to_string(options.shard_count) +
                       ": K/N with N >= 1 and K from 0 to N - 1");
    }
    if ((options.only ? 1 : 0) + (options.shard_count > 1 ? 1 : 0) +
            (options.merge_dirs.empty() ? 0 : 1) >
        1) {
      throw InputError("--only, --shard and --merge exclude one another");
    }
    if (options.only && (*options.only < 0 || *options.only >= prepared.campaign.runs)) {
      throw InputError(options.campaign_path + ": --only " + std::to_string(*options.only) +
                       ": the campaign has runs 0 to " +
                       std::to_string(prepared.campaign.runs - 1));
    }
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  } catch (const YAML::Exception& e) {
    err << "error: " << prepared.campaign.mission_path << ": " << e.what() << "\n";
    return 2;
  }
  const campaign::Campaign& campaign = prepared.campaign;
  const OutcomeColumns& columns = prepared.columns;
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec || !fs::is_directory(options.out_dir)) {
    err << "error: --out " << options.out_dir << ": cannot make the folder"
        << (ec ? ": " + ec.message() : std::string()) << "\n";
    return 1;
  }

  // The runs to make: one (--only), a shard's (--shard K/N: every N-th from K), or all.
  std::vector<long> indices;
  if (options.only) {
    indices.push_back(*options.only);
  } else {
    for (long i = options.shard_index; i < campaign.runs; i += options.shard_count) {
      indices.push_back(i);
    }
  }
  const long first = options.only ? *options.only : 0;
  const long count = static_cast<long>(indices.size());
  std::vector<RunOutcome> results(static_cast<std::size_t>(count));
  if (!options.merge_dirs.empty()) {
    std::string error;
    if (!ReadShards(options.merge_dirs, campaign, columns, &results, &error)) {
      err << "error: " << error << "\n";
      return 2;
    }
  }
  // The journal: each finished run's row, appended as it finishes, so that a campaign
  // interrupted (a signal, a job's time limit, a node lost) and started again with the same
  // arguments redoes only the runs it does not hold. Removed once the outputs are written.
  const bool journaled = options.merge_dirs.empty() && !options.only;
  const std::string journal_path = (fs::path(options.out_dir) / "runs.partial.csv").string();
  std::vector<char> finished(static_cast<std::size_t>(count), 0);
  long resumed = 0;
  int journal_fd = -1;
  std::mutex journal_mutex;
  if (journaled) {
    std::error_code exists_ec;
    if (fs::exists(journal_path, exists_ec)) {
      std::string error;
      if (!ReadJournal(journal_path, campaign, columns, indices, &results, &finished, &resumed,
                       &error)) {
        err << "error: " << error << "\n";
        return 2;
      }
    }
    // Rewritten whole (the header and the rows read), so that a cut last line is dropped.
    std::string journal = HeaderOf(campaign, columns) + "\n";
    for (std::size_t k = 0; k < finished.size(); ++k) {
      if (finished[k]) journal += RowOf(campaign, results[k]);
    }
    journal_fd = ::open(journal_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (journal_fd < 0 || ::write(journal_fd, journal.data(), journal.size()) !=
                              static_cast<ssize_t>(journal.size())) {
      err << "error: " << journal_path << ": cannot write: " << std::strerror(errno) << "\n";
      if (journal_fd >= 0) ::close(journal_fd);
      return 1;
    }
  }
  int only_fd = -1;
  std::string only_path;
  if (options.only) {
    only_path = (fs::path(options.out_dir) / ("run-" + std::to_string(first) + ".csv")).string();
    only_fd = ::open(only_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (only_fd < 0) {
      err << "error: " << only_path << ": cannot write: " << std::strerror(errno) << "\n";
      return 1;
    }
  }
  const int jobs = std::max(
      1, options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<long> next{0};
  std::atomic<long> done{resumed};
  std::atomic<long> failed{0};
  std::atomic<bool> journal_failed{false};
  for (std::size_t k = 0; k < finished.size(); ++k)
    failed += finished[k] && results[k].status != "ok";
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (long k = next++; k < count; k = next++) {
      if (finished[static_cast<std::size_t>(k)]) continue;
      RunOutcome& r = results[static_cast<std::size_t>(k)];
      r.run = indices[static_cast<std::size_t>(k)];
      RunOne(prepared, r.run, only_fd, &r);
      if (r.status != "ok") ++failed;
      if (journal_fd >= 0) {
        const std::string row = RowOf(campaign, r);
        const std::lock_guard<std::mutex> lock(journal_mutex);
        if (::write(journal_fd, row.data(), row.size()) != static_cast<ssize_t>(row.size())) {
          journal_failed = true;
        }
      }
      ++done;
    }
  };
  std::vector<std::thread> threads;
  if (options.merge_dirs.empty()) {
    for (int t = 0; t < std::min<long>(jobs, count); ++t) threads.emplace_back(worker);
  } else {
    for (const RunOutcome& r : results) failed += r.status != "ok";
    done = count;
  }
  ProgressBar bar(stderr);  // draws only on a terminal
  const bool show = !options.quiet && bar.enabled();
  while (show && done.load() < count) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const long d = done.load();
    std::ostringstream label;
    label << d << "/" << count << " runs, " << failed.load() << " not ok";
    if (d > resumed) {
      label << ", ETA " << std::fixed << std::setprecision(0)
            << elapsed / static_cast<double>(d - resumed) * static_cast<double>(count - d) << " s";
    }
    bar.Update(static_cast<double>(d) / static_cast<double>(count), label.str());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::thread& t : threads) t.join();
  if (show) bar.Done();
  if (only_fd >= 0) ::close(only_fd);
  if (journal_fd >= 0 && (::close(journal_fd) != 0 || journal_failed)) {
    err << "error: " << journal_path << ": cannot write\n";
    return 1;
  }

  // runs.csv: one row per run, in the runs' order (independent of jobs and completion order).
  const std::string runs_path =
      (fs::path(options.out_dir) /
       (options.only ? "run-" + std::to_string(first) + "-row.csv" : std::string("runs.csv")))
          .string();
  {
    std::ofstream csv(runs_path);
    csv << HeaderOf(campaign, columns) << "\n";
    for (const RunOutcome& r : results) csv << RowOf(campaign, r);
    csv.flush();
    if (!csv) {
      err << "error: " << runs_path << ": cannot write\n";
      return 1;
    }
  }

  // runs.h5: the same rows as columns (hdf5_table.h).
  const std::string h5_path =
      (fs::path(options.out_dir) /
       (options.only ? "run-" + std::to_string(first) + "-row.h5" : std::string("runs.h5")))
          .string();
  {
    campaign::Hdf5Table table;
    table.number_names = {"run", "anomalies"};
    table.number_columns.assign(2, {});
    table.text_names = {"seed", "status"};
    table.text_columns.assign(2, {});
    for (const campaign::Dispersion& d : campaign.dispersions) table.number_names.push_back(d.path);
    for (const std::string& name : columns.names) table.number_names.push_back(name);
    table.number_columns.resize(table.number_names.size());
    for (long k = 0; k < count; ++k) {
      const RunOutcome& r = results[static_cast<std::size_t>(k)];
      table.text_columns[0].push_back(SeedText(campaign, r.run));
      table.text_columns[1].push_back(r.status);
      table.number_columns[0].push_back(static_cast<double>(r.run));
      table.number_columns[1].push_back(r.anomalies);
      std::size_t c = 2;
      for (double v : r.inputs) table.number_columns[c++].push_back(v);
      for (double v : r.outcomes) table.number_columns[c++].push_back(v);
    }
    table.attributes = {{"campaign_file", options.campaign_path},
                        {"mission_file", campaign.mission_path},
                        {"model", campaign.model},
                        {"master_seed", std::to_string(campaign.seed)},
                        {"runs", std::to_string(campaign.runs)}};
    const Status written = campaign::WriteHdf5Table(h5_path, table);
    if (!written.ok()) {
      err << "error: " << written.message() << "\n";
      return 1;
    }
  }

  // summary.md: per column mean, sigma, percentiles; the landing ellipse; the sensitivities.
  const std::string summary_path =
      (fs::path(options.out_dir) /
       (options.only ? "run-" + std::to_string(first) + "-summary.md" : std::string("summary.md")))
          .string();
  {
    std::ofstream md(summary_path);
    md << "# Campaign " << options.campaign_path << "\n\n";
    md << "Mission " << campaign.mission_path << ", model " << campaign.model << ", " << count
       << " run(s), master seed " << campaign.seed << "; " << failed.load()
       << " not ok (failed or with anomalies).\n\n";
    auto column = [&](bool input, std::size_t j) {
      std::vector<double> v;
      for (const RunOutcome& r : results) v.push_back(input ? r.inputs[j] : r.outcomes[j]);
      return v;
    };
    md << "| column | n | mean | sigma | min | p1 | p50 | p99 | max "
          "|\n|---|---|---|---|---|---|---|---|---|\n";
    auto row = [&](const std::string& name, const std::vector<double>& v) {
      const campaign::ColumnSummary s = campaign::Summarise(v);
      md << "| " << name << " | " << s.count;
      for (double x : {s.mean, s.sigma, s.min, s.p01, s.p50, s.p99, s.max}) {
        char text[32];
        std::snprintf(text, sizeof text, "%.6g", x);  // for reading; runs.csv has every digit
        md << " | " << (std::isfinite(x) ? text : "-");
      }
      md << " |\n";
    };
    for (std::size_t j = 0; j < campaign.dispersions.size(); ++j)
      row(campaign.dispersions[j].path, column(true, j));
    for (std::size_t j = 0; j < columns.names.size(); ++j) row(columns.names[j], column(false, j));
    const campaign::Ellipse e =
        campaign::DispersionEllipse(column(false, 1), column(false, 2), 3.0);
    md << "\nLanding 3-sigma ellipse (" << e.count << " runs on the ground): centre north "
       << Fixed(e.centre_north_m, 1) << " m, east " << Fixed(e.centre_east_m, 1) << " m; semi-axes "
       << Fixed(e.semi_major_m, 1) << " m and " << Fixed(e.semi_minor_m, 1) << " m; major axis "
       << Fixed(e.orientation_deg, 1)
       << " deg from north towards east (a bivariate normal puts 98.9 % of the points inside).\n\n";
    md << "Sensitivity (Spearman rank correlation of each input with each outcome):\n\n| input |";
    for (const std::string& name : columns.names) md << " " << name << " |";
    md << "\n|---|";
    for (std::size_t j = 0; j < columns.names.size(); ++j) md << "---|";
    md << "\n";
    for (std::size_t i = 0; i < campaign.dispersions.size(); ++i) {
      md << "| " << campaign.dispersions[i].path << " |";
      for (std::size_t j = 0; j < columns.names.size(); ++j) {
        const double rho = campaign::RankCorrelation(column(true, i), column(false, j));
        char text[16];
        std::snprintf(text, sizeof text, "%.2f", rho);
        md << " " << (std::isfinite(rho) ? text : "-") << " |";
      }
      md << "\n";
    }
    md.flush();
    if (!md) {
      err << "error: " << summary_path << ": cannot write\n";
      return 1;
    }
  }
  // Every output written: the journal has served.
  if (journaled) std::remove(journal_path.c_str());
  if (!options.quiet) {
    if (resumed > 0) out << resumed << " of the runs from " << journal_path << "; ";
    out << count << " run(s), " << failed.load() << " not ok; " << runs_path << ", " << h5_path
        << ", " << summary_path;
    if (options.only) out << ", " << only_path;
    out << "\n";
  }
  return failed.load() > 0 && !options.failed_runs_ok ? 3 : 0;
}

}  // namespace parasim::app
