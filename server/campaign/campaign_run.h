// One run of a Monte Carlo campaign, and the rows of runs.csv (docs/campaign.md): what `parasim
// campaign` and a campaign session of the server (session/campaign_session.h) share, so that run
// i gives the same row in both. A run can be advanced in pieces (a server's bounded slices) or to
// its end in one call; either way it computes the same samples, bit for bit.
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "campaign/campaign.h"
#include "mission/mission_loader.h"
#include "sim/descent_model.h"
#include "sim/results.h"

namespace parasim::sim {
class Simulation;
}

namespace parasim::campaign {

/// The outcome columns of a mission: landing, touchdown, peaks, then each timeline event.
struct OutcomeColumns {
  std::vector<std::string> names;
  std::vector<std::string> parachutes;
  std::vector<std::string> events;
};
OutcomeColumns ColumnsOf(const mission::Mission& mission);

/// The outcome columns' positions of the landing and touchdown (ColumnsOf's order).
inline constexpr std::size_t kGroundTimeColumn = 0, kGroundNorthColumn = 1, kGroundEastColumn = 2,
                             kTouchdownAirspeedColumn = 3, kTouchdownVDownColumn = 4,
                             kPeakLoadFactorColumn = 5, kFirstParachuteColumn = 6;

/// What one run gave: its sampled inputs and its outcomes, in the columns' order.
struct RunOutcome {
  long run = 0;
  std::vector<double> inputs;
  std::vector<double> outcomes;  ///< NaN where the run did not give it
  std::string status = "ok";     ///< "ok", "anomaly: ...", or "failed: ..." (one line)
  int anomalies = 0;
};

/// A campaign ready to run: the campaign, its base mission (as text, to fingerprint each run's
/// mission, and as YAML, to disperse), the mission's folder, its outcome columns and the model.
struct PreparedCampaign {
  Campaign campaign;
  std::string mission_text;
  YAML::Node mission;
  std::string mission_dir;
  std::string mission_name;  ///< the base mission's `name`
  OutcomeColumns columns;
  sim::ModelKind model = sim::ModelKind::kSm1;
  /// Where the runs' missions may read tables (a server's folders); empty: anywhere.
  mission::FileAccess access;
};

/// Loads and checks the base mission of `campaign` (every dispersed path must name a number of
/// it) with `model` overriding the campaign's (empty: the campaign's). Throws InputError naming
/// the file, line and field.
PreparedCampaign PrepareCampaign(Campaign campaign, const std::string& model,
                                 const mission::FileAccess& access = {});

/// One run of a campaign: sampled, applied to the base mission and set up at construction (a
/// draw the mission cannot take makes a run that is done at once, failed with the reason);
/// Continue advances it.
class CampaignRun {
 public:
  /// `on_sample`, if given, receives every output sample (the initial one included), as
  /// sim::Simulation::Run gives them (`parasim campaign --only` writes them).
  CampaignRun(const PreparedCampaign& prepared, long index,
              std::function<void(const sim::Sample&)> on_sample = {});
  ~CampaignRun();
  CampaignRun(const CampaignRun&) = delete;
  CampaignRun& operator=(const CampaignRun&) = delete;

  /// Advances the run until it has ended (true: outcome() is final) or the steady clock has
  /// passed `deadline` (false: call again). At least one output sample per call.
  bool Continue(std::chrono::steady_clock::time_point deadline);
  /// To the end in one call.
  void RunToEnd() { Continue(std::chrono::steady_clock::time_point::max()); }
  bool done() const { return done_; }
  /// The simulated time reached so far (0 before the first sample).
  double sim_time_s() const;
  const RunOutcome& outcome() const { return outcome_; }
  /// Marks a finished run failed (e.g. its time history could not be written); its outcomes are
  /// dropped, as for any failed run.
  void Fail(const std::string& why);

 private:
  void Finish(const Status& status);

  const PreparedCampaign& prepared_;
  std::function<void(const sim::Sample&)> on_sample_;
  std::unique_ptr<sim::Simulation> simulation_;
  RunOutcome outcome_;
  bool initialized_ = false;
  bool done_ = false;
};

/// The header of runs.csv, without its end of line.
std::string HeaderOf(const Campaign& campaign, const OutcomeColumns& columns);
/// Run `run`'s seed as runs.csv writes it (16 hex digits).
std::string SeedText(const Campaign& campaign, long run);
/// One run's line of runs.csv, with its end of line.
std::string RowOf(const Campaign& campaign, const RunOutcome& outcome);

}  // namespace parasim::campaign
