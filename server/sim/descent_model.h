// The models a Simulation can run (SM1, SM2), behind one interface: the timeline, events,
// roots and outputs of sim/simulation.cc are the same for both; what differs (the state layout,
// the residual, how a parachute is placed at line stretch, which suspension elements switch
// between slack and taut) lives here.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "mission/mission.h"
#include "physics/gust_field.h"
#include "physics/sm1.h"
#include "physics/wind.h"
#include "sim/results.h"

namespace parasim::sim {

enum class ModelKind { kSm1, kSm2 };

/// "sm1" / "sm2".
const char* ModelName(ModelKind kind);
/// Every model's name, for option checks and messages: {"sm1", "sm2"}.
std::vector<std::string> ModelNames();
/// Parses "sm1" / "sm2"; anything else is an error naming the allowed values.
StatusOr<ModelKind> ParseModelName(const std::string& name);

/// What a descent model holds that changes during a run, beyond the state vector and the mode
/// (a checkpoint carries it over, sim/checkpoint.h): the steady wind in use (SetWind replaces
/// the mission's), what the payload table's range watch has seen, SM2's gust field.
struct DescentModelState {
  std::vector<physics::WindSample> wind;
  struct TableWatch {
    long count = 0;  ///< observed samples outside the table's range
    double first_t_s = 0, first_deg = 0, first_beta_deg = 0;  ///< the first of them
    std::string first_what;  ///< which angle: "pitch-plane", "lateral-plane", "total" or ""
  } table_watch;
  std::optional<physics::GustField::State> gusts;  ///< SM2 with turbulence only
};

class DescentModel {
 public:
  virtual ~DescentModel() = default;

  virtual ModelKind kind() const = 0;
  virtual int size() const = 0;

  /// F(t, y, y') into r.
  virtual void Residual(double t, const double* y, const double* yp, const physics::Sm1Mode& mode,
                        double* r) = 0;
  /// For the iteration matrix's columns (solver::DaeSystem::ColumnResidual): the residual at a
  /// point that differs from the last BeginColumns' in component j alone, the same bits as
  /// Residual there. The default evaluates Residual.
  virtual bool HasColumnResiduals() const { return false; }
  virtual void BeginColumns(double t, const double* y, const physics::Sm1Mode& mode) {
    (void)t, (void)y, (void)mode;
  }
  virtual void ColumnResidual(double t, const double* y, const double* yp,
                              const physics::Sm1Mode& mode, int j, double* r) {
    (void)j;
    Residual(t, y, yp, mode, r);
  }

  /// The payload's quantities and one ParachuteQuantities per parachute (for samples, event
  /// records and the snatch decision).
  virtual const physics::Sm1Quantities& Observe(double t, const double* y,
                                                const physics::Sm1Mode& mode) = 0;
  /// What the model adds to a sample beyond the common quantities (SM2: canopy attitude).
  /// Call after Observe with the same arguments.
  virtual void CompleteSample(const double* y, const physics::Sm1Mode& mode,
                              Sample* sample) const = 0;
  /// The length strain is measured on (SM1: l_0; SM2: the riser's rest length).
  virtual double StrainLength(int parachute) const = 0;
  /// The altitude of a state (-z over the flat Earth; SM1 over a round Earth: geodetic).
  virtual double AltitudeM(const double* y) const { return -y[physics::Sm1StateLayout::kDown]; }

  /// Puts parachute `index` at line stretch (its state in y, its elements' taut flags in mode);
  /// the mode's stage, status and bridles are already set.
  virtual void InitializeAtSnatch(double t, std::vector<double>* y, physics::Sm1Mode* mode,
                                  int index, double velocity_deficit_m_s) = 0;
  /// The canopy's speed at the start of a reefing stage (for Knacke's rule).
  virtual double ParachuteSpeed(const double* y, int index) const = 0;

  /// Suspension elements of an active parachute that switch between slack and taut: element
  /// e in [0, SwitchCount) has the root function Switch(...) and the flag SwitchTaut(...).
  virtual int SwitchCount(const physics::ParachuteMode& mode, int index) const = 0;
  /// Computes what the switch functions need at (t, y) once, before Switch calls.
  virtual void PrepareSwitches(double t, const double* y, const physics::Sm1Mode& mode) = 0;
  virtual double Switch(int index, int element) const = 0;
  virtual bool SwitchTaut(const physics::ParachuteMode& mode, int element) const = 0;
  virtual void SetSwitchTaut(physics::ParachuteMode* mode, int element, bool taut) const = 0;

  /// Sets every element's slack/taut flag consistent with the state where it plainly is not
  /// (a slack element stretching, a taut one pushing), e.g. after a restart that changed the
  /// flag of another element. True if a flag changed.
  virtual bool MakeSwitchesConsistent(double t, const double* y, physics::Sm1Mode* mode) = 0;
  /// After Observe(t, y, mode): false if MakeSwitchesConsistent(t, y, &mode) would change a
  /// flag, judged from the observed quantities (so that the check at every sample costs no
  /// second evaluation of the suspension). Default: always consistent.
  virtual bool ObservedSwitchesConsistent(const physics::Sm1Mode& mode) const {
    (void)mode;
    return true;
  }

  /// Marks the components that stay frozen while `mode` holds (solver::DaeSystem::
  /// FrozenComponents): frozen[i] for i < size(), all false on entry. Default: none.
  virtual void FrozenComponents(const physics::Sm1Mode& mode, bool* frozen) const {
    (void)mode;
    (void)frozen;
  }

  /// Marks the components left out of the integrator's error test while `mode` holds
  /// (solver::DaeSystem::ExcludedFromErrorTest): excluded[i] for i < size(), all false on entry.
  /// Default: none.
  virtual void ExcludedFromErrorTest(const physics::Sm1Mode& mode, bool* excluded) const {
    (void)mode;
    (void)excluded;
  }

  /// What the model noticed while observed (a table left its range, ...), for the run's
  /// warnings. Default: nothing.
  virtual std::vector<std::string> Warnings() const { return {}; }

  /// Normalises every attitude quaternion of y (at each restart).
  virtual void Normalize(std::vector<double>* y) const = 0;
  /// Replaces the steady wind.
  virtual void SetWind(const physics::WindProfile& wind) = 0;

  /// What changes during a run (DescentModelState), and back: RestoreState on a model made
  /// for the same mission continues the one SaveState was read of. INVALID_ARGUMENT for a state
  /// that cannot be this model's (a gust field where it has none, or none where it has one, an
  /// unknown angle name, more gust samples than a field holds).
  virtual DescentModelState SaveState() const = 0;
  virtual Status RestoreState(const DescentModelState& state) = 0;
};

/// The model of `kind` for a mission. Fails with a clear message when the mission lacks what
/// the model needs (SM2: each parachute's `sm2.aero_table`).
StatusOr<std::unique_ptr<DescentModel>> MakeDescentModel(ModelKind kind,
                                                         const mission::Mission& mission);

}  // namespace parasim::sim
