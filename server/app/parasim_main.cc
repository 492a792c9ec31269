// parasim: offline runs and tools for the parachute-payload flight-dynamics engine.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/calibrate_command.h"
#include "app/run_command.h"

int main(int argc, char** argv) {
  CLI::App app{"parasim: flight dynamics of entry capsules under parachutes (SM1)"};
  app.set_version_flag("--version", PARASIM_VERSION);
  app.require_subcommand(1);

  parasim::app::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Simulate a mission from its initial state to the ground; print the event table "
             "and the peak loads");
  run_cmd->add_option("mission", run.mission_path, "Mission file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  run_cmd->add_option("--model", run.model, "Flight-dynamics model")
      ->check(CLI::IsMember({"sm1"}))
      ->capture_default_str();
  run_cmd->add_option("--out", run.csv_path, "Write the time history to this CSV file");
  run_cmd->add_option("--rate", run.rate_hz,
                      "Output rate in Hz (default: the mission's integrator.output_interval_s)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--until-altitude", run.until_altitude_m,
                      "End the run when descending through this altitude (m)");
  run_cmd->add_option("--plot", run.plot_dir,
                      "Render the figures (PNG) into this folder (needs python3-matplotlib)");
  run_cmd->add_flag("--quiet,-q", run.quiet, "Print nothing but errors and warnings");

  std::string calibration_path;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate", "Fit mission parameters to published event altitudes (see the calibration "
                   "file's format in docs/calibration.md)");
  calibrate_cmd->add_option("calibration", calibration_path, "Calibration file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (*run_cmd) return parasim::app::RunMission(run, std::cout, std::cerr);
  if (*calibrate_cmd) return parasim::app::RunCalibrate(calibration_path, std::cout, std::cerr);
  return 2;
}
