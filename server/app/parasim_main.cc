// parasim: offline runs and tools for the parachute-payload flight-dynamics engine.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "app/calibrate_command.h"
#include "app/campaign_command.h"
#include "app/run_command.h"
#include "app/spectrum_command.h"
#include "common/cli_checks.h"
#include "sim/descent_model.h"

int main(int argc, char** argv) {
  CLI::App app{"parasim: flight dynamics of entry capsules under parachutes (models SM1 and SM2)"};
  app.set_version_flag("--version", PARASIM_VERSION);
  app.require_subcommand(1);

  parasim::app::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand(
      "run",
      "Simulate a mission from its initial state to the ground; print the event table "
      "and the peak loads");
  run_cmd->add_option("mission", run.mission_path, "Mission file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  run_cmd
      ->add_option("--model", run.model,
                   "Flight-dynamics model: sm1 (parachutes on the flight path) or sm2 (6-DOF "
                   "canopies, added-mass tensor, distributed suspension, turbulence)")
      ->check(CLI::IsMember(parasim::sim::ModelNames()))
      ->capture_default_str();
  run_cmd->add_option("--out", run.csv_path, "Write the time history to this CSV file");
  run_cmd
      ->add_option("--rate", run.rate_hz,
                   "Output rate in Hz (default: the mission's integrator.output_interval_s)")
      ->check(parasim::cli::kPositive);
  run_cmd->add_option("--until-altitude", run.until_altitude_m,
                      "End the run when descending through this altitude (m)");
  run_cmd->add_option("--plot", run.plot_dir,
                      "Render the figures (PNG) into this folder (needs python3-matplotlib)");
  run_cmd->add_flag("--quiet,-q", run.quiet, "Print nothing but errors and warnings");

  std::string calibration_path;
  CLI::App* calibrate_cmd =
      app.add_subcommand("calibrate",
                         "Fit mission parameters to published event altitudes (see the calibration "
                         "file's format in docs/calibration.md)");
  calibrate_cmd->add_option("calibration", calibration_path, "Calibration file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);

  parasim::app::SpectrumOptions spectrum;
  CLI::App* spectrum_cmd = app.add_subcommand(
      "spectrum",
      "Compare the spectra of one signal in two CSV files (time histories or flight "
      "logs) by the index of similarity (see docs/spectrum.md)");
  spectrum_cmd->add_option("a", spectrum.a_path, "Signal a: CSV file (the numerator of I_k)")
      ->required()
      ->check(CLI::ExistingFile);
  spectrum_cmd->add_option("b", spectrum.b_path, "Signal b: CSV file")
      ->required()
      ->check(CLI::ExistingFile);
  spectrum_cmd
      ->add_option("--signal", spectrum.signal, "Column: a full name (q_deg_s) or a short one (q)")
      ->capture_default_str();
  spectrum_cmd->add_option("--from", spectrum.from_s, "Window start (s)")->required();
  spectrum_cmd->add_option("--to", spectrum.to_s, "Window end (s)")->required();
  spectrum_cmd
      ->add_option("--dt", spectrum.dt_s, "Common grid interval (s); default the coarser signal's")
      ->check(parasim::cli::kPositive);
  spectrum_cmd->add_option("--window", spectrum.window, "Window function")
      ->check(CLI::IsMember({"hann", "none"}))
      ->capture_default_str();
  spectrum_cmd
      ->add_option("--max-frequency", spectrum.max_frequency_Hz,
                   "Sum the indices up to this frequency (Hz); default all lines")
      ->check(parasim::cli::kPositive);
  spectrum_cmd->add_option("--out", spectrum.out_path, "Write both amplitude spectra to this CSV");

  parasim::app::CampaignOptions campaign;
  long campaign_only = -1;
  CLI::App* campaign_cmd = app.add_subcommand(
      "campaign",
      "Run a Monte Carlo dispersion campaign: every run of the campaign file's dispersions of the "
      "mission, on all cores; one row per run and a summary (see docs/campaign.md)");
  campaign_cmd->add_option("campaign", campaign.campaign_path, "Campaign file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  campaign_cmd->add_option("--out", campaign.out_dir, "Folder for runs.csv and summary.md")
      ->required();
  campaign_cmd
      ->add_option("--jobs,-j", campaign.jobs, "Runs at once (default: one per hardware thread)")
      ->check(CLI::Range(1, 1024));
  campaign_cmd
      ->add_option("--model", campaign.model, "sm1 or sm2 (default: the campaign file's, else sm1)")
      ->check(CLI::IsMember(parasim::sim::ModelNames()));
  campaign_cmd
      ->add_option("--only", campaign_only,
                   "Run only this run index (0-based) and write its time history run-I.csv")
      ->check(parasim::cli::kNonNegative);
  std::string campaign_shard;
  campaign_cmd->add_option("--shard", campaign_shard,
                           "K/N: only the runs i with i mod N = K, e.g. one job of a Slurm array "
                           "(scripts/slurm-campaign.sh); K may name the environment variable "
                           "holding it (JOB_COMPLETION_INDEX/N in a Kubernetes Indexed Job); "
                           "merge the shards with --merge");
  campaign_cmd->add_option("--merge", campaign.merge_dirs,
                           "Make no run: read the runs.csv of these shards' folders and write the "
                           "whole campaign's runs.csv, runs.h5 and summary.md into --out");
  campaign_cmd->add_flag("--quiet,-q", campaign.quiet, "No progress bar, no closing line");
  campaign_cmd->add_flag("--failed-runs-ok", campaign.failed_runs_ok,
                         "Exit 0 even when runs failed or had anomalies (they are in the tables; "
                         "default: exit 3), for a job array's shards whose merge waits on them");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (*run_cmd) return parasim::app::RunMission(run, std::cout, std::cerr);
  if (*calibrate_cmd) return parasim::app::RunCalibrate(calibration_path, std::cout, std::cerr);
  if (*spectrum_cmd) return parasim::app::RunSpectrum(spectrum, std::cout, std::cerr);
  if (*campaign_cmd) {
    if (campaign_only >= 0) campaign.only = campaign_only;
    std::string shard_error;
    if (!campaign_shard.empty() &&
        !parasim::app::ParseShard(campaign_shard, &campaign, &shard_error)) {
      std::cerr << "error: " << shard_error << "\n";
      return 2;
    }
    return parasim::app::RunCampaign(campaign, std::cout, std::cerr);
  }
  return 2;
}
