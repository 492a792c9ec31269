#include "sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/all_finite.h"
#include "mission/mission_parameters.h"
#include "physics/quaternion.h"
#include "physics/riser.h"
#include "physics/symmetric3.h"
#include "sim/sm1_setup.h"
#include "sim/trim.h"

namespace parasim::sim {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Two times closer than this are the same instant (well below any physical time scale and far
// above the round-off of times of a few thousand seconds).
constexpr double kSameTime_s = 1e-9;
// Most integrator returns (roots, stop times) between two samples before the run is declared
// stalled: far above any mission's events and riser switches in one output interval.
constexpr long kMaxReturnsPerSample = 100000;
using L = physics::Sm1StateLayout;

std::string FormatNumber(double value, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << value;
  return os.str();
}

}  // namespace

Simulation::Simulation(std::shared_ptr<const mission::Mission> mission, SimulationOptions options)
    : mission_(std::move(mission)),
      mission_fingerprint_(mission_ ? mission_->fingerprint : std::string()),
      options_(options) {}

Simulation::~Simulation() = default;

std::vector<std::string> Simulation::parachute_names() const {
  std::vector<std::string> names;
  for (const mission::Parachute& p : mission_->parachutes) names.push_back(p.name);
  return names;
}

solver::IdaStats Simulation::solver_stats() const {
  solver::IdaStats s = earlier_solver_stats_;
  if (!integrator_) return s;
  const solver::IdaStats now = integrator_->stats();
  s.steps += now.steps;
  s.residual_evals += now.residual_evals;
  s.jacobian_evals += now.jacobian_evals;
  s.jacobian_residual_evals += now.jacobian_residual_evals;
  s.nonlinear_iterations += now.nonlinear_iterations;
  s.linear_setups += now.linear_setups;
  s.restarts += now.restarts;
  s.root_evals += now.root_evals;
  s.error_test_failures += now.error_test_failures;
  s.nonlinear_failures += now.nonlinear_failures;
  if (now.steps > 0) {
    s.last_step_s = now.last_step_s;
    s.last_order = now.last_order;
  }
  return s;
}

int Simulation::ParachuteIndex(const std::string& name) const {
  for (size_t i = 0; i < mission_->parachutes.size(); ++i) {
    if (mission_->parachutes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Status Simulation::InitialState(std::vector<double>* y) {
  // Both models share SM1's payload block (sm2_state.h): the payload's initial state, given or
  // trimmed (payload alone, no parachute open), comes from SM1; the rest starts at zero.
  const mission::InitialState& init = mission_->initial;
  const physics::Sm1Model sm1(MakeSm1Parameters(*mission_));
  if (!init.trim) {
    *y = MakeGivenInitialState(*mission_, sm1);
    y->resize(static_cast<size_t>(model_->size()), 0.0);
    return OkStatus();
  }
  TrimRequest request;
  request.altitude_m = init.altitude_m;
  request.heading_deg = init.heading_deg;
  request.north_m = init.north_m;
  request.east_m = init.east_m;
  request.airspeed_guess_m_s = init.airspeed_m_s;
  request.fix_flight_path = init.trim_fix_flight_path;
  request.flight_path_angle_deg = init.flight_path_angle_deg;
  StatusOr<TrimResult> trim = TrimStabilisedFall(sm1, mode_, request);
  if (!trim.ok()) return trim.status();
  *y = trim->state;
  y->resize(static_cast<size_t>(model_->size()), 0.0);
  return OkStatus();
}

Status Simulation::SetUpModel() {
  // SM2 runs with its own calibration, the mission's sm2.calibration values (mission_parameters.h).
  if (options_.model == ModelKind::kSm2 && !mission_->sm2.calibration.empty()) {
    StatusOr<mission::Mission> calibrated = mission::WithSm2Calibration(*mission_);
    if (!calibrated.ok()) return calibrated.status();
    mission_ = std::make_shared<const mission::Mission>(std::move(calibrated).value());
  }
  const mission::Mission& m = *mission_;
  StatusOr<std::unique_ptr<DescentModel>> model = MakeDescentModel(options_.model, m);
  if (!model.ok()) return model.status();
  model_ = std::move(model).value();
  output_interval_s_ = options_.output_interval_s.value_or(m.integrator.output_interval_s);
  max_time_s_ = options_.max_time_s.value_or(m.integrator.max_time_s);
  if (!(output_interval_s_ > 0)) return InvalidArgumentError("output interval must be > 0 s");
  return OkStatus();
}

std::unique_ptr<solver::IdaIntegrator> Simulation::NewIntegrator() {
  const mission::Integrator& settings = mission_->integrator;
  solver::IdaSettings ida;
  ida.relative_tolerance = settings.relative_tolerance;
  ida.absolute_tolerance = settings.absolute_tolerance;
  ida.max_step_s = settings.max_step_s;
  ida.restart_step_s = settings.restart_step_s;
  // The Gauss-Jordan inverse for both models: faster than SUNDIALS' dense solver (compiled with
  // optimisation) at these sizes, whose triangular solves are scalar loops. Measured side by side
  // on the ARD mission: SUNDIALS' takes 22 % (SM1) and 29 % (SM2) more instructions and 21 % and
  // 20 % more wall time; results equal to the integrator's tolerance.
  ida.linear_solver = solver::DenseLinearSolver::kGaussJordan;
  auto integrator = std::make_unique<solver::IdaIntegrator>(static_cast<solver::DaeSystem*>(this),
                                                            model_->size(), ida);
  if (options_.step_observer) {
    integrator->SetStepObserver(
        [this](const solver::IdaIntegrator& i) { options_.step_observer(i, mode_); });
  }
  return integrator;
}

Status Simulation::Initialize() {
  if (initialized_) return FailedPreconditionError("simulation already initialized");
  if (Status s = SetUpModel(); !s.ok()) return s;
  const mission::Mission& m = *mission_;
  mode_ = MakeInitialMode(m);

  std::vector<double> y;
  if (Status s = InitialState(&y); !s.ok()) return s;
  const double h0 = model_->AltitudeM(y.data());
  for (double kink : m.environment.atmosphere->KinkAltitudes()) {
    if (kink > m.integrator.ground_altitude_m && kink < h0 + 1000) {
      atmosphere_kinks_m_.push_back(kink);
    }
  }

  event_fired_.assign(m.events.size(), false);
  event_due_s_.assign(m.events.size(), std::nullopt);
  fill_end_s_.assign(m.parachutes.size(), kInf);
  commanded_.assign(m.parachutes.size(), CommandTrace{});
  timeline_disreefs_.assign(m.parachutes.size(), 0);
  timeline_bridles_cut_.assign(m.parachutes.size(), 0);
  inflations_.assign(m.parachutes.size(), InflationWatch{});
  line_stretch_pending_.assign(m.parachutes.size(), false);
  for (size_t i = 0; i < m.events.size(); ++i) {
    const mission::Trigger& trigger = m.events[i].trigger;
    if (trigger.kind == mission::TriggerKind::kTime) event_due_s_[i] = trigger.time_s;
    // An altitude event above the start altitude has passed already: it fires at once.
    if (trigger.kind == mission::TriggerKind::kAltitude && trigger.altitude_m >= h0) {
      event_due_s_[i] = 0.0;
      warnings_.push_back("event '" + m.events[i].name + "' at " +
                          FormatNumber(trigger.altitude_m) + " m is at or above the start (" +
                          FormatNumber(h0) + " m): fired at t = 0");
    }
  }

  integrator_ = NewIntegrator();
  initialized_ = true;
  if (Status s = ProcessDueTimes(0.0, &y); !s.ok()) return s;
  if (Status s = RestartHere(0.0, y); !s.ok()) return s;
  y_work_ = y;
  MakeSample(0.0, y.data(), &current_);
  peaks_.Update(current_);
  WatchInflations();
  return OkStatus();
}

void Simulation::RebuildRoots() {
  const mission::Mission& m = *mission_;
  roots_.clear();
  roots_.push_back({RootKind::kGround, 0, 0, m.integrator.ground_altitude_m, -1});
  if (options_.stop_altitude_m) {
    roots_.push_back({RootKind::kStopAltitude, 0, 0, *options_.stop_altitude_m, -1});
  }
  for (size_t i = 0; i < m.events.size(); ++i) {
    const mission::Trigger& trigger = m.events[i].trigger;
    if (trigger.kind == mission::TriggerKind::kAltitude && !event_fired_[i] && !event_due_s_[i]) {
      roots_.push_back({RootKind::kAltitudeEvent, static_cast<int>(i), 0, trigger.altitude_m, -1});
    }
  }
  for (double kink : atmosphere_kinks_m_) {
    roots_.push_back({RootKind::kAtmosphereKink, 0, 0, kink, 0});
  }
  for (const mission::AltitudeMassRamp& ramp : m.vehicle.mass_ramps) {
    roots_.push_back({RootKind::kMassRamp, 0, 0, ramp.start_altitude_m, 0});
    roots_.push_back({RootKind::kMassRamp, 0, 0, ramp.end_altitude_m, 0});
  }
  for (size_t i = 0; i < mode_.parachutes.size(); ++i) {
    const physics::ParachuteMode& p = mode_.parachutes[i];
    const int index = static_cast<int>(i);
    for (int e = 0; e < model_->SwitchCount(p, index); ++e) {
      roots_.push_back({RootKind::kRiser, index, e, 0, model_->SwitchTaut(p, e) ? -1 : +1});
    }
  }
}

Status Simulation::RestartHere(double t, const std::vector<double>& y) {
  // Renormalise the quaternions at every restart (MODEL.md, "Frames and conventions").
  std::vector<double> y0 = y;
  model_->Normalize(&y0);
  if (model_->MakeSwitchesConsistent(t, y0.data(), &mode_)) ++riser_switches_;
  WatchLineStretch(t, y0);
  RebuildRoots();
  t_restart_ = t;
  return integrator_->Restart(t, y0.data(), nullptr, t + output_interval_s_);
}

double Simulation::NextStopTime() const {
  const double now = integrator_->t();
  double next = kInf;
  for (size_t i = 0; i < event_due_s_.size(); ++i) {
    if (event_due_s_[i] && *event_due_s_[i] > now + kSameTime_s) {
      next = std::min(next, *event_due_s_[i]);
    }
  }
  for (double t : fill_end_s_) {
    if (t > now + kSameTime_s) next = std::min(next, t);
  }
  for (const ScheduledCommand& c : pending_commands_) {
    if (c.due_s > now + kSameTime_s) next = std::min(next, c.due_s);
  }
  return next;
}

Status Simulation::ProcessDueTimes(double t, std::vector<double>* y) {
  const mission::Mission& m = *mission_;
  bool changed = true;
  while (changed) {  // an event may schedule others at the same instant
    changed = false;
    if (Status s = ApplyDueCommands(t, y, &changed); !s.ok()) return s;
    for (size_t i = 0; i < mode_.parachutes.size(); ++i) {
      if (fill_end_s_[i] <= t + kSameTime_s) {
        fill_end_s_[i] = kInf;
        physics::ParachuteMode& p = mode_.parachutes[i];
        if (p.status == physics::CanopyStatus::kInflating &&
            p.stage + 1 == static_cast<int>(m.parachutes[i].stages.size())) {
          p.status = physics::CanopyStatus::kOpen;
        }
        const int index = static_cast<int>(i);
        const std::string stage = std::to_string(p.stage + 1);
        RecordEvent(m.parachutes[i].name + ".stage" + stage + "_inflated", EventKind::kInflated,
                    index, m.parachutes[i].name + " stage " + stage + " at its full drag area", t,
                    *y);
        InflationFilled(index, t, *y);
        changed = true;
      }
    }
    for (size_t i = 0; i < m.events.size(); ++i) {
      if (!event_fired_[i] && event_due_s_[i] && *event_due_s_[i] <= t + kSameTime_s) {
        if (Status s = FireEvent(static_cast<int>(i), t, y); !s.ok()) return s;
        changed = true;
      }
    }
  }
  return OkStatus();
}

Status Simulation::FireEvent(int event_index, double t, std::vector<double>* y) {
  const mission::Mission& m = *mission_;
  const mission::Event& event = m.events[static_cast<size_t>(event_index)];
  event_fired_[static_cast<size_t>(event_index)] = true;
  event_due_s_[static_cast<size_t>(event_index)] = std::nullopt;
  // The record holds the state at the instant the event fires, before its actions (the load a
  // release cuts, not the zero after it); the parachute records of its actions follow it.
  int parachute = -1;
  for (const mission::Action& action : event.actions) {
    if (action.kind == mission::ActionKind::kMark ||
        action.kind == mission::ActionKind::kMassChange) {
      continue;
    }
    const int index = ParachuteIndex(action.parachute);
    parachute = (parachute == -1 || parachute == index) ? index : -2;  // -2: more than one
  }
  const size_t record = events_.size();
  RecordEvent(event.name, EventKind::kTimeline, std::max(parachute, -1), "", t, *y);
  std::string what;
  for (const mission::Action& action : event.actions) {
    std::string one;
    if (Status s = ApplyTimelineAction(action, t, y, &one); !s.ok()) {
      return Status(s.code(), "event '" + event.name + "': " + s.message());
    }
    if (!what.empty() && !one.empty()) what += "; ";
    what += one;
  }
  events_[record].what = what;
  for (size_t j = 0; j < m.events.size(); ++j) {
    const mission::Trigger& trigger = m.events[j].trigger;
    if (!event_fired_[j] && trigger.kind == mission::TriggerKind::kAfterEvent &&
        trigger.after_event == event.name) {
      event_due_s_[j] = t + trigger.delay_s;
    }
  }
  return OkStatus();
}

Status Simulation::StartStage(int index, int stage, double t, double speed_m_s, std::string* what) {
  const mission::Parachute& chute = mission_->parachutes[static_cast<size_t>(index)];
  physics::ParachuteMode& p = mode_.parachutes[static_cast<size_t>(index)];
  const double start_fraction = p.stage >= 0 ? physics::DragAreaFraction(p.fill, t) : 0.0;
  double target = 0;
  for (int k = 0; k <= stage; ++k) target += chute.stages[static_cast<size_t>(k)].fraction;
  const mission::ReefingStage& spec = chute.stages[static_cast<size_t>(stage)];
  double fill_time_s = 0;
  if (spec.fill_time_s) {
    fill_time_s = *spec.fill_time_s;
  } else {
    // Knacke's rule with the diameter this stage opens to, D_0 sqrt(sum lambda) of one canopy
    // (MODEL.md, "Inflation and reefing"), and the canopy's speed at the stage start.
    const double diameter_m = chute.nominal_diameter_m * std::sqrt(target);
    fill_time_s = physics::KnackeFillTimeS(diameter_m, std::max(speed_m_s, 1.0));
    if (!physics::KnackeRuleInRange(diameter_m, speed_m_s)) {
      warnings_.push_back("Knacke's fill-time rule used outside its range for " + chute.name +
                          " stage " + std::to_string(stage + 1) +
                          " (D = " + FormatNumber(diameter_m) +
                          " m, V = " + FormatNumber(speed_m_s) + " m/s)");
    }
  }
  p.stage = stage;
  p.status = physics::CanopyStatus::kInflating;
  p.fill = physics::StageFill{t, fill_time_s, start_fraction, target, spec.exponent};
  fill_end_s_[static_cast<size_t>(index)] = t + fill_time_s;
  *what = chute.name + " stage " + std::to_string(stage + 1) + " fills in " +
          FormatNumber(fill_time_s, 3) + " s";
  return OkStatus();
}

Status Simulation::ApplyAction(const mission::Action& action, double t, std::vector<double>* y,
                               std::string* what) {
  const mission::Mission& m = *mission_;
  if (action.kind == mission::ActionKind::kMark) {
    *what = "";
    return OkStatus();
  }
  if (action.kind == mission::ActionKind::kMassChange) {
    const mission::MassChange& c = action.mass_change;
    if (c.mass_kg) mode_.mass.mass_kg = *c.mass_kg;
    if (c.inertia_kg_m2) mode_.mass.inertia_kg_m2 = *c.inertia_kg_m2;
    if (c.cg_B_m) mode_.mass.cg_B_m = *c.cg_B_m;
    *what = "mass " + FormatNumber(mode_.mass.mass_kg, 6) + " kg";
    return OkStatus();
  }
  const int index = ParachuteIndex(action.parachute);
  if (index < 0) return NotFoundError("no parachute named '" + action.parachute + "'");
  const mission::Parachute& chute = m.parachutes[static_cast<size_t>(index)];
  physics::ParachuteMode& p = mode_.parachutes[static_cast<size_t>(index)];
  const mission::Suspension& sus = chute.suspension;
  // The parachute's own record holds the state before the action, as its cause's does.
  EventRecord effect = MakeRecord("", EventKind::kTimeline, index, "", t, *y);
  auto record_effect = [&](EventKind kind, const std::string& what_happened) {
    effect.kind = kind;
    effect.name = chute.name + "." + EventKindName(kind);
    effect.what = what_happened;
    events_.push_back(effect);
  };
  auto set_load_path = [&]() {
    p.stiffness_N_m = physics::SeriesStiffnessN_m(sus.riser_stiffness_N_m, sus.bridle_stiffness_N_m,
                                                  p.bridles_left);
    p.damping_N_s_m = sus.damping_N_s_m
                          ? *sus.damping_N_s_m
                          : physics::DampingFromRatioN_s_m(sus.damping_ratio.value_or(0),
                                                           p.stiffness_N_m, chute.mass_kg);
  };
  switch (action.kind) {
    case mission::ActionKind::kSnatch: {
      if (p.status != physics::CanopyStatus::kStowed) {
        return FailedPreconditionError(chute.name + " is " + CanopyStatusName(p.status) +
                                       ", not stowed: it cannot be deployed");
      }
      set_load_path();
      p.taut_elements = 0;
      // Stage 1 fills at the canopy's speed at line stretch, the payload's minus the deficit.
      const double snatch_speed_m_s = std::abs(model_->Observe(t, y->data(), mode_).airspeed_m_s -
                                               chute.deployment_velocity_deficit_m_s);
      std::string stage_text;
      if (Status st = StartStage(index, 0, t, snatch_speed_m_s, &stage_text); !st.ok()) return st;
      model_->InitializeAtSnatch(t, y, &mode_, index, chute.deployment_velocity_deficit_m_s);
      *what = "snatch " + chute.name + ", " + stage_text;
      record_effect(EventKind::kDeployed, *what);
      StartInflation(index);
      line_stretch_pending_[static_cast<size_t>(index)] = true;
      return OkStatus();
    }
    case mission::ActionKind::kDisreef: {
      if (!p.active()) {
        return FailedPreconditionError(chute.name + " is " +
                                       std::string(CanopyStatusName(p.status)) +
                                       ": only a deployed parachute can be disreefed");
      }
      if (p.stage + 1 >= static_cast<int>(chute.stages.size())) {
        return FailedPreconditionError(chute.name + " is already in its last stage (" +
                                       std::to_string(chute.stages.size()) + ")");
      }
      EndInflation(index, t, *y);  // a stage still filling ends here
      if (Status st =
              StartStage(index, p.stage + 1, t, model_->ParachuteSpeed(y->data(), index), what);
          !st.ok()) {
        return st;
      }
      effect.name = chute.name + ".stage" + std::to_string(p.stage + 1) + "_disreefed";
      effect.kind = EventKind::kDisreefed;
      effect.what = *what;
      events_.push_back(effect);
      StartInflation(index);
      return OkStatus();
    }
    case mission::ActionKind::kRelease: {
      if (!p.active()) {
        return FailedPreconditionError(chute.name + " is " +
                                       std::string(CanopyStatusName(p.status)) +
                                       ": only a deployed parachute can be released");
      }
      EndInflation(index, t, *y);
      p.status = physics::CanopyStatus::kReleased;
      p.taut = false;
      p.taut_elements = 0;
      fill_end_s_[static_cast<size_t>(index)] = kInf;
      line_stretch_pending_[static_cast<size_t>(index)] = false;
      *what = "release " + chute.name;
      record_effect(EventKind::kReleased, *what);
      return OkStatus();
    }
    case mission::ActionKind::kBridleCut: {
      if (p.status == physics::CanopyStatus::kReleased) {
        return FailedPreconditionError(chute.name + " is released already");
      }
      if (action.count < 1 || action.count > p.bridles_left) {
        return InvalidArgumentError("cannot cut " + std::to_string(action.count) + " bridles of " +
                                    chute.name + ": " + std::to_string(p.bridles_left) + " left");
      }
      p.bridles_left -= action.count;
      // Bridles are cut from the last one: their elements (1 + i, i >= bridles_left) go.
      p.taut_elements &= (2u << p.bridles_left) - 1u;
      *what = "cut " + std::to_string(action.count) + " bridle(s) of " + chute.name;
      const std::string cut_text = *what + " (" + std::to_string(p.bridles_left) + " left)";
      bool released = false;
      if (p.bridles_left == 0) {
        if (p.active()) {
          EndInflation(index, t, *y);
          p.status = physics::CanopyStatus::kReleased;
          p.taut = false;
          p.taut_elements = 0;
          fill_end_s_[static_cast<size_t>(index)] = kInf;
          line_stretch_pending_[static_cast<size_t>(index)] = false;
          *what += ": released";
          released = true;
        }
      } else {
        set_load_path();
      }
      record_effect(EventKind::kBridleCut, cut_text);
      if (released) record_effect(EventKind::kReleased, "released: its last bridle cut");
      return OkStatus();
    }
    default:
      return InternalError("unhandled action");
  }
}

Status Simulation::ApplyTimelineAction(const mission::Action& action, double t,
                                       std::vector<double>* y, std::string* what) {
  const int index = ParachuteIndex(action.parachute);
  if (index < 0 || action.kind == mission::ActionKind::kMark ||
      action.kind == mission::ActionKind::kMassChange) {
    return ApplyAction(action, t, y, what);
  }
  const size_t i = static_cast<size_t>(index);
  const mission::Parachute& chute = mission_->parachutes[i];
  const physics::ParachuteMode& p = mode_.parachutes[i];
  const CommandTrace& by = commanded_[i];
  const bool released = p.status == physics::CanopyStatus::kReleased;
  auto skip = [&](const std::string& action_text, const std::string& why, double command_s) {
    *what = action_text + " skipped: " + chute.name + " " + why +
            " by command at t = " + FormatNumber(command_s, 6) + " s";
    return OkStatus();
  };
  switch (action.kind) {
    case mission::ActionKind::kSnatch:
      if (p.status != physics::CanopyStatus::kStowed && by.deployed_s) {
        return skip("snatch " + chute.name, "was already deployed", *by.deployed_s);
      }
      break;
    case mission::ActionKind::kDisreef: {
      // The timeline's n-th disreef of a parachute is to its stage n + 1 (0-based n).
      const int target_stage = ++timeline_disreefs_[i];
      if (released && by.released_s) {
        return skip("disreef " + chute.name, "was already released", *by.released_s);
      }
      if (p.active() && p.stage >= target_stage && by.disreefed_s) {
        return skip("disreef " + chute.name + " to stage " + std::to_string(target_stage + 1),
                    "was already in stage " + std::to_string(p.stage + 1) + ", disreefed",
                    *by.disreefed_s);
      }
      break;
    }
    case mission::ActionKind::kRelease:
      if (released && by.released_s) {
        return skip("release " + chute.name, "was already released", *by.released_s);
      }
      break;
    case mission::ActionKind::kBridleCut: {
      const int target_left =
          chute.suspension.bridle_count - (timeline_bridles_cut_[i] += action.count);
      if (released && by.released_s) {
        return skip("cut " + std::to_string(action.count) + " bridle(s) of " + chute.name,
                    "was already released", *by.released_s);
      }
      if (by.bridles_cut_s) {
        const int count = p.bridles_left - std::max(target_left, 0);
        if (count <= 0) {
          return skip("cut " + std::to_string(action.count) + " bridle(s) of " + chute.name,
                      "had only " + std::to_string(p.bridles_left) + " left, cut",
                      *by.bridles_cut_s);
        }
        if (count != action.count) {
          mission::Action rest = action;
          rest.count = count;
          if (Status s = ApplyAction(rest, t, y, what); !s.ok()) return s;
          *what += " (of " + std::to_string(action.count) +
                   ": the others were cut by command at t = " + FormatNumber(*by.bridles_cut_s, 6) +
                   " s)";
          return OkStatus();
        }
      }
      break;
    }
    default:
      break;
  }
  return ApplyAction(action, t, y, what);
}

EventRecord Simulation::MakeRecord(const std::string& name, EventKind kind, int parachute,
                                   const std::string& what, double t,
                                   const std::vector<double>& y) {
  const physics::Sm1Quantities& q = model_->Observe(t, y.data(), mode_);
  EventRecord record;
  record.name = name;
  record.kind = kind;
  if (parachute >= 0) {
    record.parachute = mission_->parachutes[static_cast<size_t>(parachute)].name;
    record.parachute_riser_force_N = q.parachutes[static_cast<size_t>(parachute)].riser_force_N;
  }
  record.what = what;
  record.time_s = t;
  record.altitude_m = q.altitude_m;
  record.airspeed_m_s = q.airspeed_m_s;
  record.load_factor_g = q.load_factor_g;
  for (const physics::ParachuteQuantities& pq : q.parachutes) {
    record.riser_force_N += pq.riser_force_N;
  }
  return record;
}

void Simulation::RecordEvent(const std::string& name, EventKind kind, int parachute,
                             const std::string& what, double t, const std::vector<double>& y) {
  events_.push_back(MakeRecord(name, kind, parachute, what, t, y));
}

void Simulation::StartInflation(int parachute) {
  InflationWatch& w = inflations_[static_cast<size_t>(parachute)];
  w.open = true;
  w.filled = false;
  w.stage = mode_.parachutes[static_cast<size_t>(parachute)].stage;
  w.has_peak = false;
}

bool Simulation::OfferPeak(InflationWatch* w, const EventRecord& candidate) {
  if (w->has_peak && candidate.parachute_riser_force_N <= w->peak.parachute_riser_force_N) {
    return false;
  }
  w->has_peak = true;
  w->peak = candidate;
  return true;
}

void Simulation::WatchInflations() {
  for (size_t i = 0; i < inflations_.size() && i < current_.parachutes.size(); ++i) {
    InflationWatch& w = inflations_[i];
    if (!w.open) continue;
    EventRecord candidate;
    candidate.time_s = current_.time_s;
    candidate.altitude_m = current_.altitude_m;
    candidate.airspeed_m_s = current_.airspeed_m_s;
    candidate.load_factor_g = current_.load_factor_g;
    for (const ParachuteSample& p : current_.parachutes) candidate.riser_force_N += p.riser_force_N;
    candidate.parachute_riser_force_N = current_.parachutes[i].riser_force_N;
    // After the fill, the first later sample that is no new maximum: the opening load has
    // peaked (the fill's end may be this sample's instant, already offered).
    if (!OfferPeak(&w, candidate) && w.filled && candidate.time_s > w.peak.time_s + kSameTime_s) {
      CloseInflation(static_cast<int>(i));
    }
  }
}

void Simulation::InflationFilled(int parachute, double t, const std::vector<double>& y) {
  InflationWatch& w = inflations_[static_cast<size_t>(parachute)];
  if (!w.open) return;
  w.filled = true;
  if (!OfferPeak(&w, MakeRecord("", EventKind::kPeakLoad, parachute, "", t, y))) {
    CloseInflation(parachute);
  }
}

void Simulation::EndInflation(int parachute, double t, const std::vector<double>& y) {
  InflationWatch& w = inflations_[static_cast<size_t>(parachute)];
  if (!w.open) return;
  OfferPeak(&w, MakeRecord("", EventKind::kPeakLoad, parachute, "", t, y));
  CloseInflation(parachute);
}

void Simulation::CloseInflation(int parachute) {
  InflationWatch& w = inflations_[static_cast<size_t>(parachute)];
  w.open = false;
  const std::string& name = mission_->parachutes[static_cast<size_t>(parachute)].name;
  const std::string stage = std::to_string(w.stage + 1);
  EventRecord peak = w.peak;
  peak.name = name + ".stage" + stage + "_peak_load";
  peak.kind = EventKind::kPeakLoad;
  peak.parachute = name;
  peak.what = name + " stage " + stage + " inflation: largest riser force " +
              FormatNumber(peak.parachute_riser_force_N / 1000, 4) + " kN";
  events_.push_back(peak);
}

void Simulation::EndInflations(double t, const std::vector<double>& y) {
  for (size_t i = 0; i < inflations_.size(); ++i) EndInflation(static_cast<int>(i), t, y);
}

void Simulation::WatchLineStretch(double t, const std::vector<double>& y) {
  for (size_t i = 0; i < line_stretch_pending_.size(); ++i) {
    const physics::ParachuteMode& p = mode_.parachutes[i];
    if (!line_stretch_pending_[i] || !p.active() || !p.taut) continue;
    line_stretch_pending_[i] = false;
    const std::string& name = mission_->parachutes[i].name;
    RecordEvent(name + ".line_stretch", EventKind::kLineStretch, static_cast<int>(i),
                name + " riser taut: the snatch load begins", t, y);
  }
}

void Simulation::MakeSample(double t, const double* y, Sample* s) {
  const physics::Sm1Quantities& q = model_->Observe(t, y, mode_);
  s->time_s = t;
  s->north_m = y[L::kNorth];
  s->east_m = y[L::kEast];
  s->altitude_m = q.altitude_m;
  s->v_north_m_s = q.v_E_m_s[0];
  s->v_east_m_s = q.v_E_m_s[1];
  s->v_down_m_s = q.v_E_m_s[2];
  s->airspeed_m_s = q.airspeed_m_s;
  s->mach = q.airspeed_m_s / q.air.speed_of_sound_m_s;
  s->density_kg_m3 = q.air.density_kg_m3;
  s->dynamic_pressure_Pa = 0.5 * q.air.density_kg_m3 * q.airspeed_m_s * q.airspeed_m_s;
  s->alpha_deg = q.alpha_rad * kRadToDeg;
  s->beta_deg = q.beta_rad * kRadToDeg;
  s->flight_path_deg = q.flight_path_rad * kRadToDeg;
  const Eigen::Vector4d e = Eigen::Map<const Eigen::Vector4d>(y + L::kE0).normalized();
  // q.C_BE is EarthToBody(e) for this y (to rounding): its angles are EulerFromQuaternion(e)'s.
  const Eigen::Vector3d euler = physics::EulerFromEarthToBody(q.C_BE);
  s->roll_deg = euler[0] * kRadToDeg;
  s->pitch_deg = euler[1] * kRadToDeg;
  s->yaw_deg = euler[2] * kRadToDeg;
  s->e0 = e[0];
  s->e1 = e[1];
  s->e2 = e[2];
  s->e3 = e[3];
  s->p_deg_s = q.w_B_rad_s[0] * kRadToDeg;
  s->q_deg_s = q.w_B_rad_s[1] * kRadToDeg;
  s->r_deg_s = q.w_B_rad_s[2] * kRadToDeg;
  s->load_factor_g = q.load_factor_g;
  // What the sensors respond to (sensors/sensors.h). The specific force is the same sum as the
  // load factor's; the angular acceleration is Euler's equation with the moments about the CG.
  const Eigen::Vector3d force_B = q.aero_force_B_N + q.riser_force_B_N;
  s->specific_force_B_m_s2 = force_B / q.mass_kg;
  const Eigen::Vector3d w = q.w_B_rad_s;
  s->angular_acceleration_B_rad_s2 = physics::SolveSymmetric3(
      q.inertia_kg_m2, q.aero_moment_B_Nm + q.riser_moment_B_Nm - w.cross(q.inertia_kg_m2 * w));
  s->cg_B_m = mode_.mass.cg_B_m;
  s->static_pressure_Pa = q.air.pressure_Pa;
  s->mass_kg = q.mass_kg;
  s->path_length_m = y[L::kPath];
  s->parachutes.resize(mode_.parachutes.size());
  for (size_t i = 0; i < mode_.parachutes.size(); ++i) {
    const physics::ParachuteMode& m = mode_.parachutes[i];
    const physics::ParachuteQuantities& pq = q.parachutes[i];
    ParachuteSample& out = s->parachutes[i];
    out.status = m.status;
    out.stage = m.stage + 1;
    out.drag_area_m2 = pq.drag_area_m2;
    out.canopy_force_N = pq.drag_N;
    out.riser_force_N = pq.riser_force_N;
    out.strain = m.active() ? pq.elongation_m / model_->StrainLength(static_cast<int>(i)) : 0.0;
    out.speed_m_s = pq.speed_m_s;
    out.added_mass_kg = pq.added_mass_kg;
    out.taut = m.active() && m.taut;
  }
  model_->CompleteSample(y, mode_, s);
}

Status Simulation::Finish(const std::string& reason, double t, const double* y) {
  finished_ = true;
  finish_reason_ = reason;
  y_work_.assign(y, y + integrator_->size());
  MakeSample(t, y, &current_);
  peaks_.Update(current_);
  WatchInflations();
  EndInflations(t, y_work_);
  WatchAnomalies(true);
  CollectModelWarnings();
  return OkStatus();
}

void Simulation::CollectModelWarnings() {
  // Also when the run fails: a table looked up outside its range (end rows held, or a 2-D grid
  // clamped) is a likely cause of a collapsed step, and the message must not be lost with it.
  for (const std::string& w : model_->Warnings()) warnings_.push_back(w);
}

void Simulation::WatchAnomalies(bool end_of_run) {
  const size_t n = mode_.parachutes.size();
  if (active_since_s_.size() != n) {
    active_since_s_.assign(n, std::nullopt);
    riser_loaded_.assign(n, false);
    strain_reported_.assign(n, false);
  }
  // Called at every sample: the names are read in place (a copy of them was 7 % of an SM1 run).
  for (size_t i = 0; i < n; ++i) {
    const std::string& name = mission_->parachutes[i].name;
    const ParachuteSample& p = current_.parachutes[i];
    const bool active = mode_.parachutes[i].active();
    if (active && !active_since_s_[i]) active_since_s_[i] = current_.time_s;
    if (active && p.riser_force_N > 0) riser_loaded_[i] = true;
    if (active && p.strain > kMaxPlausibleStrain && !strain_reported_[i]) {
      strain_reported_[i] = true;
      RecordAnomaly(static_cast<int>(i),
                    name + " riser stretched to " + FormatNumber(100 * p.strain, 3) +
                        " % strain (more than " + FormatNumber(100 * kMaxPlausibleStrain) +
                        " %) at t = " + FormatNumber(current_.time_s, 6) + " s");
    }
    // An open parachute that never loaded its riser: reported when it leaves (released) or at
    // the end of the run.
    if (active_since_s_[i] && !riser_loaded_[i] && (!active || end_of_run)) {
      RecordAnomaly(static_cast<int>(i),
                    name + " was deployed at t = " + FormatNumber(*active_since_s_[i], 6) +
                        " s but its riser never carried a load (to t = " +
                        FormatNumber(current_.time_s, 6) + " s)");
      riser_loaded_[i] = true;  // reported once
    }
  }
}

void Simulation::RecordAnomaly(int parachute, const std::string& text) {
  anomalies_.push_back(text);
  warnings_.push_back("anomaly: " + text);
  RecordEvent("anomaly", EventKind::kAnomaly, parachute, text, current_.time_s, y_work_);
}

int Simulation::Residual(double t, const double* y, const double* yp, double* r) {
  model_->Residual(t, y, yp, mode_, r);
  // A NaN or an infinity anywhere: recoverable, IDA retries with a smaller step.
  return AllFinite(r, integrator_->size()) ? 0 : 1;
}

int Simulation::ColumnResidual(double t, const double* y, const double* yp, int j, double* r) {
  model_->ColumnResidual(t, y, yp, mode_, j, r);
  return AllFinite(r, integrator_->size()) ? 0 : 1;  // as Residual
}

void Simulation::Roots(double t, const double* y, const double* /*yp*/, double* g) {
  const double altitude_m = model_->AltitudeM(y);
  bool prepared = false;  // the suspension's switch functions, computed once if any is needed
  for (size_t i = 0; i < roots_.size(); ++i) {
    const RootSpec& root = roots_[i];
    if (root.kind != RootKind::kRiser) {
      g[i] = altitude_m - root.altitude_m;
      continue;
    }
    if (!prepared) {
      model_->PrepareSwitches(t, y, mode_);
      prepared = true;
    }
    g[i] = model_->Switch(root.index, root.element);
  }
}

void Simulation::RootDirections(int* directions) const {
  for (size_t i = 0; i < roots_.size(); ++i) directions[i] = roots_[i].direction;
}

StatusOr<bool> Simulation::Advance() {
  if (!initialized_) return FailedPreconditionError("Initialize() first");
  if (finished_) return false;
  double target = sample_origin_s_ + static_cast<double>(sample_index_ + 1) * output_interval_s_;
  const bool last = target >= max_time_s_;
  if (last) target = max_time_s_;
  long returns_this_sample = 0;
  while (true) {
    // The next known discontinuity is always IDA's stop time, also beyond this sample: IDA's
    // steps run ahead of the samples, and must not cross it.
    const double stop = NextStopTime();
    if (stop < kInf) {
      if (!integrator_->has_stop_time() || integrator_->stop_time() != stop) {
        if (Status s = integrator_->SetStopTime(stop); !s.ok()) {
          finished_ = true;
          finish_reason_ = "fault: " + s.message();
          return s;
        }
      }
    } else if (integrator_->has_stop_time()) {
      integrator_->ClearStopTime();
    }
    StatusOr<solver::AdvanceResult> result = integrator_->Advance(std::min(target, stop));
    if (!result.ok()) {
      finished_ = true;
      finish_reason_ = "fault: " + result.status().message();
      CollectModelWarnings();
      return result.status();
    }
    const double t = result->t;
    const double* y = integrator_->y();
    y_work_.assign(y, y + integrator_->size());
    if (options_.progress_check) {
      if (Status s = options_.progress_check(t); !s.ok()) {
        finished_ = true;
        finish_reason_ = "fault: " + s.message();
        CollectModelWarnings();
        return s;
      }
    }
    // Restarts at roots and stop times are bounded per sample too: endless switching (a riser
    // chattering between slack and taut at one instant) ends the run instead of looping.
    if (++returns_this_sample > kMaxReturnsPerSample) {
      finished_ = true;
      finish_reason_ = "fault: no progress";
      CollectModelWarnings();
      return Status(StatusCode::kResourceExhausted,
                    "no progress: " + std::to_string(kMaxReturnsPerSample) +
                        " events, riser switches and restarts within one output interval, "
                        "at t = " +
                        FormatNumber(t, 9) + " s, h = " + FormatNumber(-y_work_[L::kDown], 7) +
                        " m");
    }
    using Outcome = solver::AdvanceResult::Outcome;
    if (result->outcome == Outcome::kRoot) {
      bool restart = false;
      for (size_t i = 0; i < result->roots_found.size() && i < roots_.size(); ++i) {
        if (result->roots_found[i] == 0) continue;
        const RootSpec root = roots_[i];
        switch (root.kind) {
          case RootKind::kGround:
            EndInflations(t, y_work_);
            RecordEvent("ground", EventKind::kTouchdown, -1, "end of run", t, y_work_);
            return Finish("ground reached", t, y_work_.data()).ok();
          case RootKind::kStopAltitude:
            EndInflations(t, y_work_);
            RecordEvent("stop_altitude", EventKind::kTouchdown, -1, "end of run", t, y_work_);
            return Finish("stop altitude reached", t, y_work_.data()).ok();
          case RootKind::kAltitudeEvent:
            if (Status s = FireEvent(root.index, t, &y_work_); !s.ok()) {
              finished_ = true;
              finish_reason_ = "fault: " + s.message();
              return s;
            }
            restart = true;
            break;
          case RootKind::kAtmosphereKink:
          case RootKind::kMassRamp:
            restart = true;
            break;
          case RootKind::kRiser: {
            physics::ParachuteMode& p = mode_.parachutes[static_cast<size_t>(root.index)];
            model_->SetSwitchTaut(&p, root.element, !model_->SwitchTaut(p, root.element));
            ++riser_switches_;
            restart = true;
            break;
          }
        }
      }
      // Events at the same instant scheduled by what just fired (after-event, zero delay).
      if (Status s = ProcessDueTimes(t, &y_work_); !s.ok()) return s;
      if (restart) {
        if (Status s = RestartHere(t, y_work_); !s.ok()) return s;
      }
      continue;
    }
    // IDA may report reaching the target rather than the stop time when the two coincide: what
    // is due is processed either way.
    if (result->outcome == Outcome::kReachedStop || stop <= t + kSameTime_s) {
      if (Status s = ProcessDueTimes(t, &y_work_); !s.ok()) {
        finished_ = true;
        finish_reason_ = "fault: " + s.message();
        return s;
      }
      if (Status s = RestartHere(t, y_work_); !s.ok()) return s;
      if (std::abs(t - target) > kSameTime_s) continue;
    }
    // At the sample time. A slack/taut flag left inconsistent (a transition the root functions
    // could not see, sm2 only) is corrected here and the integrator restarted; the sample's
    // own quantities show whether one is.
    MakeSample(t, y_work_.data(), &current_);
    if (!model_->ObservedSwitchesConsistent(mode_) &&
        model_->MakeSwitchesConsistent(t, y_work_.data(), &mode_)) {
      ++riser_switches_;
      if (Status s = RestartHere(t, y_work_); !s.ok()) return s;
      MakeSample(t, y_work_.data(), &current_);
    }
    ++sample_index_;
    if (last) return Finish("maximum time reached", t, y_work_.data()).ok();
    peaks_.Update(current_);
    WatchInflations();
    WatchAnomalies(false);
    return true;
  }
}

Status Simulation::Run(const std::function<void(const Sample&)>& on_sample) {
  if (!initialized_) {
    if (Status s = Initialize(); !s.ok()) return s;
  }
  if (on_sample) on_sample(current_);
  while (true) {
    StatusOr<bool> more = Advance();
    if (!more.ok()) return more.status();
    if (!*more) return OkStatus();
    if (on_sample) on_sample(current_);
  }
}

void Simulation::TraceCommand(const mission::Action& action, double t) {
  // What the timeline must not redo (ApplyTimelineAction).
  CommandTrace& trace = commanded_[static_cast<size_t>(ParachuteIndex(action.parachute))];
  switch (action.kind) {
    case mission::ActionKind::kSnatch:
      trace.deployed_s = t;
      break;
    case mission::ActionKind::kDisreef:
      trace.disreefed_s = t;
      break;
    case mission::ActionKind::kBridleCut:
      trace.bridles_cut_s = t;
      break;
    default:
      break;
  }
  if (mode_.parachutes[static_cast<size_t>(ParachuteIndex(action.parachute))].status ==
          physics::CanopyStatus::kReleased &&
      !trace.released_s) {
    trace.released_s = t;  // a release, or the last bridles cut
  }
}

Status Simulation::ApplyCommand(const mission::Action& action, const std::string& name) {
  if (!initialized_) return FailedPreconditionError("simulation not initialized");
  if (finished_) return FailedPreconditionError("the run has ended (" + finish_reason_ + ")");
  const double t = current_.time_s;
  std::vector<double> y = y_work_;
  std::string what;
  const size_t record = events_.size();
  RecordEvent(name, EventKind::kCommand, ParachuteIndex(action.parachute), "", t, y);
  if (Status s = ApplyAction(action, t, &y, &what); !s.ok()) {
    events_.resize(record);
    return s;
  }
  events_[record].what = what;
  TraceCommand(action, t);
  y_work_ = y;
  if (Status s = ProcessDueTimes(t, &y_work_); !s.ok()) return s;
  if (Status s = RestartHere(t, y_work_); !s.ok()) return s;
  // The state right after the command (the parachute deployed, released...), not the sample
  // before it: it is what a reply to the command shows.
  MakeSample(t, y_work_.data(), &current_);
  return OkStatus();
}

Status Simulation::ScheduleCommand(const std::string& name,
                                   const std::vector<mission::Action>& actions, double delay_s) {
  if (!initialized_) return FailedPreconditionError("simulation not initialized");
  if (finished_) return FailedPreconditionError("the run has ended (" + finish_reason_ + ")");
  if (!(delay_s >= 0) || !std::isfinite(delay_s)) {
    return InvalidArgumentError("a delay must be a finite number >= 0");
  }
  for (const mission::Action& a : actions) {
    if (ParachuteIndex(a.parachute) < 0) {
      return NotFoundError("no parachute '" + a.parachute + "' in mission '" + mission_->name +
                           "'");
    }
  }
  const double t = current_.time_s;
  const double due = t + delay_s;
  RecordEvent(name + "_fired", EventKind::kCommand, -1,
              delay_s > 0 ? "functions at t = " + FormatNumber(due, 9) + " s" : "functions now", t,
              y_work_);
  pending_commands_.push_back({due, name, actions});
  if (delay_s > 0) return OkStatus();
  // No delay: acts now, as a command, and current() is the state right after it.
  if (Status s = ProcessDueTimes(t, &y_work_); !s.ok()) return s;
  if (Status s = RestartHere(t, y_work_); !s.ok()) return s;
  MakeSample(t, y_work_.data(), &current_);
  return OkStatus();
}

Status Simulation::ApplyDueCommands(double t, std::vector<double>* y, bool* changed) {
  // In the order they were scheduled among those due (a stable pass over the list).
  for (size_t i = 0; i < pending_commands_.size();) {
    if (pending_commands_[i].due_s > t + kSameTime_s) {
      ++i;
      continue;
    }
    const ScheduledCommand c = pending_commands_[i];
    pending_commands_.erase(pending_commands_.begin() + static_cast<long>(i));
    *changed = true;
    // The record goes before the parachutes' own (kDeployed, ...), as a command's does.
    const size_t record = events_.size();
    RecordEvent(c.name, EventKind::kCommand, -1, "", t, *y);
    std::string what;
    for (const mission::Action& a : c.actions) {
      std::string one;
      std::vector<double> trial = *y;
      const size_t before = events_.size();
      // A device that functions into nothing (the parachute already out, no stage left) does
      // nothing: recorded, not a fault of the run.
      if (Status s = ApplyAction(a, t, &trial, &one); !s.ok()) {
        events_.resize(before);
        one = "no effect (" + s.message() + ")";
      } else {
        *y = trial;
        TraceCommand(a, t);
      }
      what += (what.empty() ? "" : "; ") + one;
    }
    events_[record].what = what;
  }
  return OkStatus();
}

Status Simulation::SetOutputInterval(double interval_s) {
  if (!(interval_s > 0) || !std::isfinite(interval_s)) {
    return InvalidArgumentError("output interval must be a positive number of seconds");
  }
  if (!initialized_) {
    options_.output_interval_s = interval_s;
    return OkStatus();
  }
  sample_origin_s_ = current_.time_s;
  sample_index_ = 0;
  output_interval_s_ = interval_s;
  return OkStatus();
}

Status Simulation::SetWind(const physics::WindProfile& wind) {
  if (!initialized_) return FailedPreconditionError("simulation not initialized");
  if (finished_) return FailedPreconditionError("the run has ended (" + finish_reason_ + ")");
  model_->SetWind(wind);
  RecordEvent("command_set_wind", EventKind::kCommand, -1, "wind changed", current_.time_s,
              y_work_);
  if (Status s = RestartHere(current_.time_s, y_work_); !s.ok()) return s;
  MakeSample(current_.time_s, y_work_.data(), &current_);  // the new wind's airspeed, at once
  return OkStatus();
}

Status Simulation::Deploy(const std::string& parachute) {
  mission::Action a;
  a.kind = mission::ActionKind::kSnatch;
  a.parachute = parachute;
  return ApplyCommand(a, "command_deploy");
}

Status Simulation::Disreef(const std::string& parachute) {
  mission::Action a;
  a.kind = mission::ActionKind::kDisreef;
  a.parachute = parachute;
  return ApplyCommand(a, "command_disreef");
}

Status Simulation::Release(const std::string& parachute) {
  mission::Action a;
  a.kind = mission::ActionKind::kRelease;
  a.parachute = parachute;
  return ApplyCommand(a, "command_release");
}

Status Simulation::CutBridles(const std::string& parachute, int count) {
  mission::Action a;
  a.kind = mission::ActionKind::kBridleCut;
  a.parachute = parachute;
  a.count = count;
  return ApplyCommand(a, "command_cut_bridles");
}

}  // namespace parasim::sim

// ---- checkpoints ----------------------------------------------------------------------------

namespace parasim::sim {

SimulationState Simulation::SaveState() const {
  SimulationState s;
  s.mission_fingerprint = mission_fingerprint_;
  s.mission_name = mission_->name;
  s.model = options_.model;
  s.stop_altitude_m = options_.stop_altitude_m;
  s.output_interval_s = output_interval_s_;
  s.max_time_s = max_time_s_;
  s.sample_origin_s = sample_origin_s_;
  s.sample_index = sample_index_;
  s.t_s = current_.time_s;
  s.y = y_work_;
  s.mode = mode_;
  s.atmosphere_kinks_m = atmosphere_kinks_m_;
  s.event_fired = event_fired_;
  s.event_due_s = event_due_s_;
  s.fill_end_s = fill_end_s_;
  s.commanded = commanded_;
  s.timeline_disreefs = timeline_disreefs_;
  s.timeline_bridles_cut = timeline_bridles_cut_;
  s.inflations = inflations_;
  s.line_stretch_pending = line_stretch_pending_;
  s.current = current_;
  s.events = events_;
  s.peaks = peaks_;
  s.warnings = warnings_;
  s.anomalies = anomalies_;
  s.active_since_s = active_since_s_;
  s.riser_loaded = riser_loaded_;
  s.strain_reported = strain_reported_;
  s.riser_switches = riser_switches_;
  s.solver_stats = solver_stats();
  s.model_state = model_->SaveState();
  s.pending_commands = pending_commands_;
  return s;
}

Status Simulation::LoadState(SimulationState s) {
  const mission::Mission& m = *mission_;
  const size_t parachutes = m.parachutes.size(), events = m.events.size();
  std::string misfit;
  auto check = [&misfit](bool ok, const std::string& what) {
    if (!ok && misfit.empty()) misfit = what;
  };
  auto count = [](size_t n) { return std::to_string(n); };
  check(s.y.size() == static_cast<size_t>(model_->size()),
        "a state of " + count(s.y.size()) + " components, the model has " +
            count(static_cast<size_t>(model_->size())));
  check(AllFinite(s.y.data(), static_cast<int>(s.y.size())), "a state that is not finite");
  check(std::isfinite(s.t_s) && s.t_s == s.current.time_s && s.t_s <= s.max_time_s,
        "a time that is not its sample's");
  check(s.output_interval_s > 0 && std::isfinite(s.output_interval_s) && s.sample_index >= 0,
        "no output interval");
  check(s.mode.parachutes.size() == parachutes && s.fill_end_s.size() == parachutes &&
            s.commanded.size() == parachutes && s.timeline_disreefs.size() == parachutes &&
            s.timeline_bridles_cut.size() == parachutes && s.inflations.size() == parachutes &&
            s.line_stretch_pending.size() == parachutes &&
            s.current.parachutes.size() == parachutes &&
            s.peaks.riser_force_N.size() == parachutes &&
            s.peaks.canopy_force_N.size() == parachutes,
        "parachutes for another count than the mission's " + count(parachutes));
  const size_t watched = s.active_since_s.size();
  check((watched == 0 || watched == parachutes) && s.riser_loaded.size() == watched &&
            s.strain_reported.size() == watched,
        "anomaly watches for another count of parachutes");
  check(s.event_fired.size() == events && s.event_due_s.size() == events,
        "events for another count than the mission's " + count(events));
  for (size_t i = 0; misfit.empty() && i < s.mode.parachutes.size(); ++i) {
    const physics::ParachuteMode& p = s.mode.parachutes[i];
    const int stages = static_cast<int>(m.parachutes[i].stages.size());
    check(p.stage >= -1 && p.stage < stages && s.inflations[i].stage >= 0 &&
              s.inflations[i].stage < std::max(stages, 1) && p.bridles_left >= 0 &&
              p.bridles_left <= m.parachutes[i].suspension.bridle_count,
          "parachute " + m.parachutes[i].name + " in a stage or with bridles it does not have");
  }
  for (const ScheduledCommand& c : s.pending_commands) {
    check(std::isfinite(c.due_s) && c.due_s + kSameTime_s >= s.t_s && !c.name.empty(),
          "a pending command '" + c.name + "' that is not due after the checkpoint's time");
    for (const mission::Action& a : c.actions) {
      check(a.kind == mission::ActionKind::kMark || a.kind == mission::ActionKind::kMassChange ||
                ParachuteIndex(a.parachute) >= 0,
            "a pending command '" + c.name + "' on a parachute '" + a.parachute +
                "' the mission does not have");
    }
  }
  if (!misfit.empty()) {
    return InvalidArgumentError("the checkpoint does not fit mission '" + m.name + "' with model " +
                                ModelName(options_.model) + ": " + misfit);
  }
  if (Status st = model_->RestoreState(s.model_state); !st.ok()) {
    return InvalidArgumentError("the checkpoint does not fit mission '" + m.name +
                                "': " + st.message());
  }
  output_interval_s_ = s.output_interval_s;
  max_time_s_ = s.max_time_s;
  sample_origin_s_ = s.sample_origin_s;
  sample_index_ = s.sample_index;
  y_work_ = std::move(s.y);
  mode_ = std::move(s.mode);
  atmosphere_kinks_m_ = std::move(s.atmosphere_kinks_m);
  event_fired_ = std::move(s.event_fired);
  event_due_s_ = std::move(s.event_due_s);
  fill_end_s_ = std::move(s.fill_end_s);
  commanded_ = std::move(s.commanded);
  timeline_disreefs_ = std::move(s.timeline_disreefs);
  timeline_bridles_cut_ = std::move(s.timeline_bridles_cut);
  inflations_ = std::move(s.inflations);
  line_stretch_pending_ = std::move(s.line_stretch_pending);
  current_ = std::move(s.current);
  events_ = std::move(s.events);
  peaks_ = std::move(s.peaks);
  warnings_ = std::move(s.warnings);
  anomalies_ = std::move(s.anomalies);
  active_since_s_ = std::move(s.active_since_s);
  riser_loaded_ = std::move(s.riser_loaded);
  strain_reported_ = std::move(s.strain_reported);
  riser_switches_ = s.riser_switches;
  earlier_solver_stats_ = s.solver_stats;
  pending_commands_ = std::move(s.pending_commands);
  initialized_ = true;
  return OkStatus();
}

Status Simulation::RestartFromCheckpoint() {
  // A fresh integrator in both the run that checkpointed and its restored copies: nothing of
  // the old one's (its counters aside) can make them differ.
  if (integrator_) earlier_solver_stats_ = solver_stats();
  integrator_ = NewIntegrator();
  if (Status s = RestartHere(current_.time_s, y_work_); !s.ok()) {
    finished_ = true;
    finish_reason_ = "fault: " + s.message();
    return s;
  }
  return OkStatus();
}

Status Simulation::Checkpoint(std::string* blob, const HilState& hil) {
  if (!initialized_) return FailedPreconditionError("Initialize() first");
  if (finished_) {
    return FailedPreconditionError("the run has ended (" + finish_reason_ +
                                   "): there is nothing to continue from a checkpoint");
  }
  if (mission_fingerprint_.empty()) {
    return FailedPreconditionError(
        "mission '" + mission_->name +
        "' has no fingerprint (it was not read by the mission loader): a checkpoint could not "
        "name the mission it belongs to");
  }
  if (integrator_->t() != current_.time_s) {
    return InternalError("the integrator is at t = " + FormatNumber(integrator_->t(), 17) +
                         " s, the current sample at " + FormatNumber(current_.time_s, 17) +
                         " s: not between samples");
  }
  SimulationState state = SaveState();
  state.hil = hil;
  *blob = EncodeCheckpoint(state);
  return RestartFromCheckpoint();
}

StatusOr<std::unique_ptr<Simulation>> Simulation::Restore(
    std::shared_ptr<const mission::Mission> mission, const std::string& blob,
    SimulationOptions options) {
  if (!mission) return InvalidArgumentError("no mission to restore a checkpoint onto");
  StatusOr<SimulationState> state = DecodeCheckpoint(blob);
  if (!state.ok()) return state.status();
  if (state->mission_fingerprint != mission->fingerprint) {
    return InvalidArgumentError(
        "the checkpoint belongs to mission '" + state->mission_name + "' (" +
        state->mission_fingerprint + "), not to mission '" + mission->name + "' (" +
        (mission->fingerprint.empty() ? std::string("no fingerprint: not read by the loader")
                                      : mission->fingerprint) +
        "): restore it with the mission file, and tables, it was taken with");
  }
  options.model = state->model;
  options.output_interval_s = state->output_interval_s;
  options.stop_altitude_m = state->stop_altitude_m;
  options.max_time_s = state->max_time_s;
  auto simulation = std::make_unique<Simulation>(std::move(mission), std::move(options));
  if (Status s = simulation->SetUpModel(); !s.ok()) return s;
  if (Status s = simulation->LoadState(std::move(state).value()); !s.ok()) return s;
  if (Status s = simulation->RestartFromCheckpoint(); !s.ok()) return s;
  return simulation;
}

}  // namespace parasim::sim
