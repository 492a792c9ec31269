// `parasim run`: one mission from its file to the ground, with the time history, the event
// table, the peaks and, if asked, the figures.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

namespace parasim::app {

struct RunOptions {
  std::string mission_path;
  std::string model = "sm1";
  std::string csv_path;           ///< empty: no time history file
  std::optional<double> rate_hz;  ///< output rate; default from the mission
  std::optional<double> until_altitude_m;
  std::string plot_dir;  ///< empty: no figures
  bool quiet = false;    ///< no tables on stdout
};

/// Runs it; returns the process exit code: 0 done, 1 simulation failure, 2 bad input.
int RunMission(const RunOptions& options, std::ostream& out, std::ostream& err);

/// What RenderPlots works from.
struct PlotInputs {
  std::string csv_path;       ///< the time history (CsvWriter's columns)
  std::string dir;            ///< the figures' folder, created if needed
  std::string run_info_path;  ///< mission, model and events (JSON); empty: none
  std::string log_path;       ///< quiet: where the script's output goes, shown only on failure
  bool quiet = false;         ///< print nothing on success
};

/// Renders the figures from a CSV time history into inputs.dir with scripts/plot_run.py;
/// returns 0 on success, otherwise writes why to err.
int RenderPlots(const PlotInputs& inputs, std::ostream& err);

}  // namespace parasim::app
