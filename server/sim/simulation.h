// One simulation of one mission: the model (SM1 or SM2, sim/descent_model.h), the IDA integrator
// and the mission timeline. No threads, no I/O: the caller pulls output samples one at a time
// (offline runs pull them as fast as they can; a server session paces or steps them) and may inject
// commands between samples (deploy, disreef, release, cut), which act at the current time.
//
// Every discontinuity stops the integrator exactly where it happens and restarts it with
// consistent derivatives (MODEL.md, "Events and the mission table"): time events, ends of
// reefing fills and after-event delays are stop times; altitude events, atmosphere layer
// boundaries, mass-ramp ends, the ground and riser slack/taut transitions are roots.
//
// Between samples a run can be checkpointed, and restored from the checkpoint elsewhere or
// later, to go on bit for bit as the run that checkpointed does (sim/checkpoint.h).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "mission/mission.h"
#include "physics/sm1.h"
#include "sim/checkpoint.h"
#include "sim/descent_model.h"
#include "sim/results.h"
#include "solver/ida_integrator.h"

namespace parasim::sim {

struct SimulationOptions {
  std::optional<double> output_interval_s;  ///< overrides the mission's
  std::optional<double> stop_altitude_m;    ///< end the run when descending through it
  std::optional<double> max_time_s;         ///< overrides the mission's
  ModelKind model = ModelKind::kSm1;
  /// Optional: called with the simulated time after every return of the integrator inside
  /// Advance (a sample, an event, a riser switch, a stop time); a status that is not OK ends the
  /// run with it (a fault). The caller's progress check: e.g. `parasim run` ends a run whose
  /// simulated time per wall second has collapsed. The simulation itself reads no clock.
  std::function<Status(double t_s)> progress_check;
  /// Optional, for diagnostics (bench/step_history.cc): called after every internal step of the
  /// integrator (solver::IdaIntegrator::SetStepObserver), with the simulation's mode as it is
  /// during that step.
  std::function<void(const solver::IdaIntegrator&, const physics::Sm1Mode&)> step_observer;
};

class Simulation : private solver::DaeSystem {
 public:
  Simulation(std::shared_ptr<const mission::Mission> mission, SimulationOptions options = {});
  ~Simulation() override;

  /// Computes the initial state (given or trimmed), fires the events due at t = 0 and starts
  /// the integrator. Must succeed before Advance.
  Status Initialize();

  /// Integrates to the next output sample (or to the end of the run, if that comes first) and
  /// makes it current(). Returns false when the run has ended (no new sample).
  StatusOr<bool> Advance();

  /// Runs to the end, calling on_sample for every sample (the initial one included).
  Status Run(const std::function<void(const Sample&)>& on_sample);

  /// A checkpoint of the run as it is now, between samples (sim/checkpoint.h: the blob). It
  /// stops the integrator here, at current().time_s, as an event does, and restarts it: from
  /// then on this run and every simulation Restore makes from the blob compute the same samples
  /// and events, bit for bit. FAILED_PRECONDITION before Initialize, after the end of the run,
  /// or for a mission without a fingerprint (one not read by the mission loader, which a
  /// checkpoint could not name); the restart's own failure as Advance would report it.
  /// Commands scheduled and not yet applied (a pyro in flight) are in it. `hil` is the
  /// session's state beyond the simulation (sensors, pyro channels fired), carried in the blob
  /// as given: DecodeCheckpoint gives it back (SimulationState::hil).
  Status Checkpoint(std::string* blob, const HilState& hil = {});

  /// A simulation of `mission` that continues from a checkpoint: initialized, current() the
  /// checkpoint's sample, events() and peaks() the run's so far; Advance goes on. What the run is
  /// (model, output interval, stop altitude, maximum time) comes from the checkpoint; only the
  /// callbacks of `options` (progress_check, step_observer) are used. INVALID_ARGUMENT for a
  /// blob that is not a checkpoint (DecodeCheckpoint's message), one of another mission (naming
  /// both), or one whose state does not fit this mission.
  static StatusOr<std::unique_ptr<Simulation>> Restore(
      std::shared_ptr<const mission::Mission> mission, const std::string& blob,
      SimulationOptions options = {});

  // Commands, acting now (between samples); each is logged as an event named after it (kind
  // kCommand), followed by the parachute's own record (kDeployed, ...), and current() is the
  // state right after it.
  //
  // A command takes precedence over the timeline: a timeline action it has made moot is skipped,
  // not a fault, and the timeline entry's record says so. A timeline snatch of a parachute
  // deployed by command, a release or bridle cut of one released by command, and a disreef to a
  // stage a command has already reached are skipped; a timeline bridle cut after bridles were cut
  // by command cuts what remains of its own count (the timeline's target: its cuts so far fewer
  // bridles left). The entry still fires (its other actions, e.g. a mass change, apply; entries
  // `after` it are scheduled as usual). Without commands, the timeline runs as written and an
  // impossible action in it is a fault.
  Status Deploy(const std::string& parachute);   ///< snatch now
  Status Disreef(const std::string& parachute);  ///< start the next reefing stage now
  Status Release(const std::string& parachute);  ///< cut the riser now
  Status CutBridles(const std::string& parachute, int count);
  /// A pyro channel fired now (mission::PyroChannel): an event `<name>_fired` now, and its
  /// actions applied `delay_s` later, as a command's (precedence over the timeline), in one
  /// event named `name` (kCommand) followed by the parachutes' own. The integrator stops exactly
  /// at that time. An action that finds nothing to act on then (the parachute already
  /// deployed, no reefing stage left) has no effect and the record says so: not a fault.
  /// With delay 0 the actions apply now and current() is the state right after them.
  /// NOT_FOUND for an unknown parachute.
  Status ScheduleCommand(const std::string& name, const std::vector<mission::Action>& actions,
                         double delay_s);
  /// Commands scheduled and not yet applied.
  size_t pending_commands() const { return pending_commands_.size(); }
  /// Samples from now on every interval_s (the next one at current time + interval_s).
  Status SetOutputInterval(double interval_s);
  /// Replaces the mission's wind from now on (a steady wind, e.g. a ground station's report).
  Status SetWind(const physics::WindProfile& wind);
  double output_interval_s() const { return output_interval_s_; }

  const Sample& current() const { return current_; }
  bool finished() const { return finished_; }
  const std::string& finish_reason() const { return finish_reason_; }
  const std::vector<EventRecord>& events() const { return events_; }
  const Peaks& peaks() const { return peaks_; }
  /// The mission as run: after Initialize with SM2, with its sm2.calibration values applied.
  const mission::Mission& mission() const { return *mission_; }
  std::vector<std::string> parachute_names() const;
  solver::IdaStats solver_stats() const;
  /// Warnings met so far (e.g. Knacke's rule used outside its range); anomalies among them.
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// Physically implausible results met so far: an open parachute whose riser never carried a
  /// load, a riser stretched beyond kMaxPlausibleStrain. Each is also an event named "anomaly"
  /// and a warning. A run with anomalies is not to be trusted.
  const std::vector<std::string>& anomalies() const { return anomalies_; }
  /// The strain beyond which a textile riser would have broken long before (50 %).
  static constexpr double kMaxPlausibleStrain = 0.5;
  /// Number of riser slack/taut switches located.
  long riser_switches() const { return riser_switches_; }
  const physics::Sm1Mode& mode() const { return mode_; }
  ModelKind model_kind() const { return options_.model; }

 private:
  // solver::DaeSystem
  int Residual(double t, const double* y, const double* yp, double* r) override;
  bool HasColumnResiduals() const override { return model_->HasColumnResiduals(); }
  void BeginColumns(double t, const double* y, const double* /*yp*/) override {
    model_->BeginColumns(t, y, mode_);
  }
  int ColumnResidual(double t, const double* y, const double* yp, int j, double* r) override;
  int RootCount() const override { return static_cast<int>(roots_.size()); }
  void Roots(double t, const double* y, const double* yp, double* g) override;
  void RootDirections(int* directions) const override;
  void FrozenComponents(bool* frozen) const override { model_->FrozenComponents(mode_, frozen); }
  void ExcludedFromErrorTest(bool* excluded) const override {
    model_->ExcludedFromErrorTest(mode_, excluded);
  }

  enum class RootKind {
    kGround,
    kStopAltitude,
    kAltitudeEvent,
    kAtmosphereKink,
    kMassRamp,
    kRiser
  };
  struct RootSpec {
    RootKind kind;
    int index = 0;          ///< event, parachute
    int element = 0;        ///< suspension element of a riser root
    double altitude_m = 0;  ///< for altitude roots
    int direction = 0;
  };

  /// The model for the mission and the model kind (SM2 with the mission's calibration applied),
  /// the output interval and the end time: what Initialize and Restore share.
  Status SetUpModel();
  std::unique_ptr<solver::IdaIntegrator> NewIntegrator();
  /// What a checkpoint holds (sim/checkpoint.h), and back (after SetUpModel; checked against
  /// the mission).
  SimulationState SaveState() const;
  Status LoadState(SimulationState state);
  /// A fresh integrator started at current().time_s from y_work_: where a checkpointed run and
  /// its restored copies go on from.
  Status RestartFromCheckpoint();
  Status InitialState(std::vector<double>* y);
  void RebuildRoots();
  Status RestartHere(double t, const std::vector<double>& y);
  double NextStopTime() const;
  /// Handles everything due at time t (stop-time discontinuities); true if the mode changed.
  Status ProcessDueTimes(double t, std::vector<double>* y);
  Status FireEvent(int event_index, double t, std::vector<double>* y);
  /// Applies one action and records the parachute's own event (kDeployed, ...) after the
  /// record of its cause.
  Status ApplyAction(const mission::Action& action, double t, std::vector<double>* y,
                     std::string* what);
  /// A timeline entry's action: skipped (with *what saying why) when a command has made it
  /// moot, else ApplyAction.
  Status ApplyTimelineAction(const mission::Action& action, double t, std::vector<double>* y,
                             std::string* what);
  /// speed_m_s: the canopy's, for Knacke's rule.
  Status StartStage(int parachute, int stage, double t, double speed_m_s, std::string* what);
  /// The record of an event at (t, y): the flight condition there; with parachute >= 0 its
  /// name and its own riser force.
  EventRecord MakeRecord(const std::string& name, EventKind kind, int parachute,
                         const std::string& what, double t, const std::vector<double>& y);
  void RecordEvent(const std::string& name, EventKind kind, int parachute, const std::string& what,
                   double t, const std::vector<double>& y);
  // One inflation per parachute at a time, and one kPeakLoad record for it: from the start of a
  // stage (snatch or disreef) through the end of its fill, and on while the riser force still
  // rises after it (the elastic riser's response lags the canopy's area: the ARD drogue's
  // stage 1 load peaks a few hundredths of a second after its fill ends). Whatever comes first,
  // the next stage, a release or the end of the run, ends it too.
  void StartInflation(int parachute);
  /// Takes candidate as the peak if its riser force is larger; true if it did.
  static bool OfferPeak(InflationWatch* w, const EventRecord& candidate);
  /// At the current sample: the peaks, and the end of the inflations that have peaked.
  void WatchInflations();
  /// At the end of the parachute's fill, (t, y) its state.
  void InflationFilled(int parachute, double t, const std::vector<double>& y);
  /// Ends parachute's inflation now, if one is in progress ((t, y) counts as its last state).
  void EndInflation(int parachute, double t, const std::vector<double>& y);
  void CloseInflation(int parachute);
  void EndInflations(double t, const std::vector<double>& y);
  /// Records kLineStretch for each deployed parachute whose riser has become taut since.
  void WatchLineStretch(double t, const std::vector<double>& y);
  void MakeSample(double t, const double* y, Sample* sample);
  /// The model's warnings (the payload table's range) into warnings_, at the end of a run.
  void CollectModelWarnings();
  Status Finish(const std::string& reason, double t, const double* y);
  /// Checks the current sample for anomalies (at every sample and at the end of the run).
  void WatchAnomalies(bool end_of_run);
  void RecordAnomaly(int parachute, const std::string& text);
  int ParachuteIndex(const std::string& name) const;
  Status ApplyCommand(const mission::Action& action, const std::string& name);
  /// The command bookkeeping of an applied action (for ApplyTimelineAction's precedence).
  void TraceCommand(const mission::Action& action, double t);
  /// Applies the scheduled commands due at t (ProcessDueTimes); *changed if any was.
  Status ApplyDueCommands(double t, std::vector<double>* y, bool* changed);

  std::shared_ptr<const mission::Mission> mission_;
  std::string mission_fingerprint_;  ///< the given mission's (mission_ is SM2's calibrated copy)
  SimulationOptions options_;
  std::unique_ptr<DescentModel> model_;
  physics::Sm1Mode mode_;
  std::unique_ptr<solver::IdaIntegrator> integrator_;
  std::vector<RootSpec> roots_;
  std::vector<double> atmosphere_kinks_m_;

  // Timeline.
  std::vector<bool> event_fired_;
  std::vector<std::optional<double>> event_due_s_;  ///< scheduled time of pending events
  std::vector<double> fill_end_s_;                  ///< per parachute, pending fill end (or inf)
  double output_interval_s_ = 0.01;
  double max_time_s_ = 3600;
  long sample_index_ = 0;  ///< samples since sample_origin_s_
  double sample_origin_s_ = 0;
  double t_restart_ = 0;

  // Per parachute: what operators did to it (for the timeline's precedence rules; CommandTrace
  // and InflationWatch are sim/checkpoint.h's) and what the timeline itself has done (its
  // disreefs and bridle cuts so far, applied or skipped).
  std::vector<CommandTrace> commanded_;
  std::vector<int> timeline_disreefs_;
  std::vector<int> timeline_bridles_cut_;
  std::vector<InflationWatch> inflations_;
  std::vector<bool> line_stretch_pending_;          ///< deployed, riser not yet taut
  std::vector<ScheduledCommand> pending_commands_;  ///< ScheduleCommand's, in order of scheduling

  Sample current_;
  std::vector<EventRecord> events_;
  Peaks peaks_;
  std::vector<std::string> warnings_;
  std::vector<std::string> anomalies_;
  // Per parachute, for WatchAnomalies: seen active at a sample since (s), its riser seen loaded,
  // its strain already reported.
  std::vector<std::optional<double>> active_since_s_;
  std::vector<bool> riser_loaded_;
  std::vector<bool> strain_reported_;
  bool initialized_ = false;
  bool finished_ = false;
  std::string finish_reason_;
  long riser_switches_ = 0;
  /// The counters of the integrators a checkpoint replaced (solver_stats() adds the current's).
  solver::IdaStats earlier_solver_stats_;
  std::vector<double> y_work_;
};

}  // namespace parasim::sim
