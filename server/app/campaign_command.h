// `parasim campaign`: a Monte Carlo dispersion campaign on all cores (docs/campaign.md).
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace parasim::app {

struct CampaignOptions {
  std::string campaign_path;
  std::string out_dir;
  int jobs = 0;              ///< 0: one per hardware thread
  std::string model;         ///< overrides the campaign file's (empty: the file's, else sm1)
  std::optional<long> only;  ///< run only this index, and write its time history
  /// --shard K/N: only the runs i with i mod N = K (a job of a cluster's array; N = 1: all).
  long shard_index = 0, shard_count = 1;
  /// --merge: make no run; read these shards' runs.csv and write the whole campaign's outputs.
  std::vector<std::string> merge_dirs;
  bool quiet = false;
  /// Exit 0, not 3, when runs failed or had anomalies (they are in the tables): for the shards of
  /// a job array, whose merge starts only when every shard succeeded.
  bool failed_runs_ok = false;
};

/// Reads `--shard K/N` into options: K a number, or the name of an environment variable that
/// holds it (JOB_COMPLETION_INDEX in a Kubernetes Indexed Job, SLURM_ARRAY_TASK_ID in a Slurm
/// array, PBS_ARRAY_INDEX, ...), so that a job's command line needs no shell. Returns false with
/// the reason in `error` (K/N malformed, the variable unset or not a whole number); whether K
/// lies in [0, N) is RunCampaign's check.
bool ParseShard(const std::string& text, CampaignOptions* options, std::string* error);

/// Exit codes: 0 every run ended on the ground without anomaly; 3 some runs failed or had
/// anomalies (all rows written, the summary says which; 0 with failed_runs_ok); 2 bad input; 1 an
/// output error.
int RunCampaign(const CampaignOptions& options, std::ostream& out, std::ostream& err);

}  // namespace parasim::app
