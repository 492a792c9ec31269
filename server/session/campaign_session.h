// A Monte Carlo campaign run inside the server (docs/campaign.md, "In the server"): a session
// whose work is the campaign's runs, one after another, each run i exactly the run `parasim
// campaign` makes (campaign/campaign_run.h), advanced in slices the manager's threads give it.
//
// Like Session it has no threads, no locks and no DDS: the manager (session_manager.h) drives it
// and publishes what it reports. Its status follows a session's:
//
//   CREATED --Start--> RUNNING <--Pause/Resume--> PAUSED
//                         | (every run done)
//                         v
//                      FINISHED          (an exception of the engine: FAULTED)
//
// PAUSE holds the run in progress between two of its output samples; RESUME goes on with it, to
// the same outcome (a run's computation does not depend on the wall clock).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "campaign/campaign_run.h"
#include "common/protocol.h"
#include "common/status.h"
#include "session/session.h"

namespace parasim::session {

/// The campaign's progress so far (the progress stream, idl::CampaignProgress): what a display
/// shows while it runs. The summaries are over the runs that reached the ground.
struct CampaignProgressView {
  std::string session_id;
  uint32_t run = 0;  ///< the session's run number (its recording folder's)
  uint64_t seq = 0;
  SessionStatus status = SessionStatus::kCreated;
  std::string fault_reason;
  std::string mission_name;
  uint32_t runs_total = 0;
  uint32_t runs_done = 0;
  uint32_t runs_not_ok = 0;     ///< failed or with anomalies (status not "ok")
  uint32_t runs_on_ground = 0;  ///< runs that gave a landing point
  int64_t current_run = -1;     ///< the run in progress, -1 if none
  double ground_north_mean_m = 0, ground_north_sigma_m = 0;
  double ground_east_mean_m = 0, ground_east_sigma_m = 0;
  double touchdown_airspeed_mean_m_s = 0, touchdown_airspeed_sigma_m_s = 0;
  double touchdown_v_down_mean_m_s = 0, touchdown_v_down_sigma_m_s = 0;
  /// The landing points' 3-sigma ellipse (campaign::DispersionEllipse's definition).
  double ellipse_semi_major_m = 0, ellipse_semi_minor_m = 0, ellipse_orientation_deg = 0;
  double elapsed_wall_s = 0;  ///< while RUNNING, since START
};

/// Running mean and sample sigma (Welford), and the co-moment with a second variable.
struct RunningMoments {
  long count = 0;
  double mean_x = 0, mean_y = 0, m2_x = 0, m2_y = 0, c_xy = 0;
  void Add(double x, double y);
  double SigmaX() const;
  double SigmaY() const;
};

class CampaignSession {
 public:
  /// A campaign from the text of a campaign file (`origin` names it in messages): its base
  /// mission and wind profiles are resolved against `missions_dir` and must lie under `access`'s
  /// folders; `model` (empty: the file's) overrides the file's, as `--model` does. A bad file is
  /// INVALID_ARGUMENT with the loader's message (file, line, field).
  static StatusOr<std::unique_ptr<CampaignSession>> Create(std::string id, const std::string& text,
                                                           const std::string& origin,
                                                           const std::string& missions_dir,
                                                           const mission::FileAccess& access,
                                                           const std::string& model,
                                                           uint32_t run_number);
  ~CampaignSession();

  /// Makes the run folder <data_dir>/<id>/<UTC>-run-<n> and writes campaign.yaml (the campaign's
  /// text) and runs.csv's header there; each finished run's row is appended as it finishes (the
  /// runs finish in order, so a complete campaign's runs.csv is `parasim campaign`'s).
  Status OpenRecording(const std::string& data_dir, const std::string& text, int64_t wall_time_ns);
  /// Flushes and closes runs.csv (a deleted or stopped campaign keeps the rows of its finished
  /// runs). The first write failure, if any.
  Status CloseRecording();
  const std::string& folder() const { return folder_; }

  Status Start(std::chrono::steady_clock::time_point now);
  Status Pause(std::chrono::steady_clock::time_point now);
  Status Resume(std::chrono::steady_clock::time_point now);
  /// The status FAULTED with `why` (an exception the manager caught).
  void ForceFault(const std::string& why);

  /// Runs (finishes runs and starts the next) until the steady clock passes `deadline` or the
  /// campaign is done; each run finished is appended to `finished`, in run order. Only while
  /// RUNNING. A row that cannot be written is returned (the campaign goes on; the manager
  /// reports it once).
  Status Continue(std::chrono::steady_clock::time_point deadline,
                  std::vector<campaign::RunOutcome>* finished);
  /// Wants a slice now (RUNNING).
  bool wants_slice() const { return status_ == SessionStatus::kRunning; }

  /// The event of a finished run (kind RUN_FINISHED, docs/protocol.md), numbered next.
  SessionEvent RunFinishedEvent(const campaign::RunOutcome& outcome);
  /// An event of the campaign itself (e.g. recording_failed), numbered next.
  SessionEvent MakeEvent(const std::string& name, EventKind kind, const std::string& message);
  /// The event of the last status change, numbered next (after Start, Pause, Resume, Continue's
  /// end of the campaign, ForceFault).
  SessionEvent StatusEvent(SessionStatus before);
  CampaignProgressView Progress(std::chrono::steady_clock::time_point now) const;
  /// Counts one more info sample (a status change): SessionInfoView.seq.
  uint64_t NextInfoSeq() { return ++info_seq_; }
  uint64_t NextProgressSeq() { return ++progress_seq_; }

  const std::string& id() const { return id_; }
  SessionStatus status() const { return status_; }
  const std::string& fault_reason() const { return fault_reason_; }
  uint32_t run_number() const { return run_number_; }
  uint64_t info_seq() const { return info_seq_; }
  const campaign::PreparedCampaign& prepared() const { return prepared_; }
  const std::string& model() const { return prepared_.campaign.model; }
  long runs_done() const { return runs_done_; }

 private:
  CampaignSession(std::string id, campaign::PreparedCampaign prepared, uint32_t run_number);
  void Accumulate(const campaign::RunOutcome& outcome);

  const std::string id_;
  const campaign::PreparedCampaign prepared_;
  const uint32_t run_number_;
  SessionStatus status_ = SessionStatus::kCreated;
  std::string fault_reason_;
  std::unique_ptr<campaign::CampaignRun> current_;
  long next_run_ = 0;
  long runs_done_ = 0, runs_not_ok_ = 0;
  RunningMoments landing_;    ///< ground north (x), east (y)
  RunningMoments touchdown_;  ///< airspeed (x), v_down (y)
  uint64_t event_seq_ = 0, info_seq_ = 0, progress_seq_ = 0;
  std::chrono::steady_clock::duration elapsed_{};  ///< RUNNING time before running_since_
  std::chrono::steady_clock::time_point running_since_{};
  std::string folder_;
  std::FILE* rows_ = nullptr;  ///< runs.csv, while recorded
  bool rows_failed_ = false;
};

}  // namespace parasim::session
