#include "sim/descent_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "physics/angles.h"
#include "physics/earth.h"
#include "physics/inverse_trig.h"
#include "physics/quaternion.h"
#include "physics/riser.h"
#include "physics/sm2.h"
#include "sim/sm1_setup.h"
#include "sim/sm2_setup.h"

namespace parasim::sim {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
using L1 = physics::Sm1StateLayout;
using L2 = physics::Sm2StateLayout;

// The same wind, bit for bit (a restored model keeps the mission's own when it is).
bool SameWind(const std::vector<physics::WindSample>& a,
              const std::vector<physics::WindSample>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].altitude_m != b[i].altitude_m || a[i].north_m_s != b[i].north_m_s ||
        a[i].east_m_s != b[i].east_m_s) {
      return false;
    }
  }
  return true;
}

void NormalizeQuaternionAt(std::vector<double>* y, int index) {
  Eigen::Map<Eigen::Vector4d> e(y->data() + index);
  e.normalize();
}

constexpr double kDegToRad = M_PI / 180.0;

/// Watches, at the observed (output) samples, the angles the payload's table is looked up at:
/// outside the rows' range the table holds its end row, which is no data (a capsule table of
/// 90-270 deg met by a body flying apex first gives a side force at zero sideslip). The run
/// goes on; its warnings say where and how often.
class TableRangeWatch {
 public:
  explicit TableRangeWatch(const mission::Aerodynamics& aero)
      : table_(&aero.table), table_2d_(aero.table_2d.get()), path_(aero.table_path) {}

  void Watch(double t, double angle_rad, const char* what) {
    if (table_2d_ != nullptr || table_->Covers(angle_rad)) return;
    Record(t, angle_rad, 0.0, what);
  }
  /// For a 2-D table: both angles of the lookup.
  void Watch2D(double t, double alpha_rad, double beta_rad) {
    if (table_2d_ == nullptr || table_2d_->Covers(alpha_rad, beta_rad)) return;
    Record(t, alpha_rad, beta_rad, "");
  }

  DescentModelState::TableWatch Save() const {
    return {count_, first_t_, first_deg_, first_beta_deg_, first_what_};
  }
  Status Restore(const DescentModelState::TableWatch& state) {
    // first_what_ points at one of the names Watch is given.
    const char* what = nullptr;
    for (const char* name : {"", "pitch-plane", "lateral-plane", "total"}) {
      if (state.first_what == name) what = name;
    }
    if (what == nullptr || state.count < 0) {
      return InvalidArgumentError("a table watch of angle '" + state.first_what + "' and count " +
                                  std::to_string(state.count) + " is none of this model's");
    }
    count_ = state.count;
    first_t_ = state.first_t_s;
    first_deg_ = state.first_deg;
    first_beta_deg_ = state.first_beta_deg;
    first_what_ = what;
    return OkStatus();
  }

  std::vector<std::string> Warnings() const {
    if (count_ == 0) return {};
    char text[1024];
    if (table_2d_ != nullptr) {
      std::snprintf(text, sizeof text,
                    "the payload's 2-D aerodynamic table %s covers alpha %.6g..%.6g deg and beta "
                    "%.6g..%.6g deg, but the flight was at alpha %.4g deg, beta %.4g deg at t = "
                    "%.6g s (%ld observed samples outside its range); the angles were clamped to "
                    "the grid there: extend the table (alpha in [0, 360], beta in [-90, 90] deg)",
                    path_.c_str(), table_2d_->first_alpha_deg(), table_2d_->last_alpha_deg(),
                    table_2d_->first_beta_deg(), table_2d_->last_beta_deg(), first_deg_,
                    first_beta_deg_, first_t_, count_);
      return {text};
    }
    std::snprintf(text, sizeof text,
                  "the payload's aerodynamic table %s covers alpha %.6g..%.6g deg, but the %s "
                  "angle was %.4g deg at t = %.6g s (%ld observed samples outside its range); "
                  "its end rows were held there (unless equal, they meet with a jump at alpha = 0 "
                  "= 360 deg, where a run can chatter until the step size collapses): extend the "
                  "table (any range in [0, 360] deg is accepted)",
                  path_.c_str(), table_->first_alpha_deg(), table_->last_alpha_deg(), first_what_,
                  first_deg_, first_t_, count_);
    return {text};
  }

 private:
  void Record(double t, double angle_rad, double beta_rad, const char* what) {
    if (count_ == 0) {
      first_t_ = t;
      first_deg_ = physics::WrapTwoPi(angle_rad) * kRadToDeg;
      first_beta_deg_ = beta_rad * kRadToDeg;
      first_what_ = what;
    }
    ++count_;
  }

  const physics::AeroTable* table_;
  const physics::AeroTable2D* table_2d_;  ///< null unless the mission gives `table_2d`
  std::string path_;
  long count_ = 0;
  double first_t_ = 0, first_deg_ = 0, first_beta_deg_ = 0;
  const char* first_what_ = "";
};

// ---- SM1 ------------------------------------------------------------------------------------

class Sm1Descent final : public DescentModel {
 public:
  explicit Sm1Descent(const mission::Mission& mission)
      : mission_(mission),
        model_(std::make_unique<physics::Sm1Model>(MakeSm1Parameters(mission))),
        table_watch_(mission.vehicle.aero) {
    scratch_.parachutes.resize(mission.parachutes.size());
  }

  ModelKind kind() const override { return ModelKind::kSm1; }
  int size() const override { return model_->layout().size(); }

  void Residual(double t, const double* y, const double* yp, const physics::Sm1Mode& mode,
                double* r) override {
    model_->Residual(t, y, yp, mode, &scratch_, r);
  }

  const physics::Sm1Quantities& Observe(double t, const double* y,
                                        const physics::Sm1Mode& mode) override {
    model_->ComputeQuantities(t, y, mode, &scratch_);
    physics::Sm1Model::CompleteOutputAngles(&scratch_);
    // SM1 looks its table up at the pitch-plane angle and at the lateral plane's (sm1.cc), which
    // ComputeQuantities kept.
    if (scratch_.airspeed_m_s > 0) {
      table_watch_.Watch2D(t, scratch_.alpha_rad, scratch_.beta_rad);
      table_watch_.Watch(t, scratch_.alpha_rad, "pitch-plane");
      table_watch_.Watch(t, scratch_.table_alpha_rad, "lateral-plane");
    }
    return scratch_;
  }
  std::vector<std::string> Warnings() const override { return table_watch_.Warnings(); }
  void CompleteSample(const double* y, const physics::Sm1Mode&, Sample* s) const override {
    if (!model_->parameters().round_earth) return;
    // Round Earth: geodetic position, and north / east as arcs on the ellipsoid from the start
    // (meridian and prime-vertical radii at the current latitude: for plots, not geodesy).
    const physics::Ellipsoid& e = model_->parameters().earth.ellipsoid;
    const physics::Geodetic g =
        physics::EcefToGeodetic(Eigen::Map<const Eigen::Vector3d>(y + L1::kNorth), e);
    const double e2 = e.f * (2 - e.f), sp = std::sin(g.latitude_rad);
    const double w = 1 - e2 * sp * sp;
    const double N = e.a_m / std::sqrt(w), M = e.a_m * (1 - e2) / (w * std::sqrt(w));
    const double lat0 = mission_.initial.latitude_deg * kDegToRad;
    const double lon0 = mission_.initial.longitude_deg * kDegToRad;
    s->has_geodetic = true;
    s->latitude_deg = g.latitude_rad / kDegToRad;
    s->longitude_deg = g.longitude_rad / kDegToRad;
    s->north_m = (g.latitude_rad - lat0) * (M + g.altitude_m);
    s->east_m = std::remainder(g.longitude_rad - lon0, 2 * M_PI) * (N + g.altitude_m) *
                std::cos(g.latitude_rad);
  }
  double AltitudeM(const double* y) const override { return model_->AltitudeM(y); }
  double StrainLength(int index) const override {
    return mission_.parachutes[static_cast<size_t>(index)].suspension.unstretched_length_m;
  }

  void InitializeAtSnatch(double t, std::vector<double>* y, physics::Sm1Mode* mode, int index,
                          double deficit_m_s) override {
    const mission::Parachute& chute = mission_.parachutes[static_cast<size_t>(index)];
    physics::ParachuteMode& p = mode->parachutes[static_cast<size_t>(index)];
    // Line stretch: the parachute trails its attachment point by l_0 (delta = 0) on the point's
    // own air-relative path (e_R along P's velocity), with the point's speed minus the
    // deployment deficit (delta' = deficit).
    model_->ComputeQuantities(t, y->data(), *mode, &scratch_);
    const Eigen::Vector3d v_P_B =
        model_->AttachmentAirVelocityB(index, scratch_.v_air_B_m_s, scratch_.w_B_rad_s, mode->mass);
    const double P_speed_m_s = v_P_B.norm();
    const Eigen::Vector3d e_B =
        P_speed_m_s > 0 ? Eigen::Vector3d(v_P_B / P_speed_m_s) : Eigen::Vector3d(-1, 0, 0);
    const Eigen::Matrix3d C_B_state = physics::Sm1Model::StateFrameToBody(y->data());
    const Eigen::Vector3d e_F = C_B_state.transpose() * e_B;
    for (int k = 0; k < 3; ++k) {
      (*y)[static_cast<size_t>(L1::RiserDirection(index) + k)] = e_F[k];
    }
    (*y)[static_cast<size_t>(L1::Separation(index))] = chute.suspension.unstretched_length_m;
    const Eigen::Vector3d direction_B = model_->RiserDirectionB(
        index, y->data(), C_B_state, scratch_.v_air_B_m_s, scratch_.airspeed_m_s);
    (*y)[static_cast<size_t>(L1::ParachuteSpeed(index))] =
        model_->RiserEndSpeedM_s(index, direction_B, scratch_.v_air_B_m_s, scratch_.airspeed_m_s,
                                 scratch_.w_B_rad_s, mode->mass) -
        deficit_m_s;
    // At line stretch delta = 0 exactly, on the switching surface: the riser loads if the
    // separation grows, i.e. if delta' = deficit > 0, or with no deficit if the canopy
    // decelerates faster than the payload (delta'' > 0, evaluated with the riser slack). The
    // switch functions' hysteresis (Switch) catches a transition this first guess gets wrong.
    p.taut = false;
    if (deficit_m_s > 0) {
      p.taut = true;
      return;
    }
    model_->ComputeQuantities(t, y->data(), *mode, &scratch_);
    const physics::Sm1Quantities& q = scratch_;
    const physics::ParachuteQuantities& pq = q.parachutes[static_cast<size_t>(index)];
    const Eigen::Vector3d& path_B = pq.direction_B;
    const double payload_accel = path_B.dot(q.aero_force_B_N + q.riser_force_B_N) / q.mass_kg +
                                 q.gravity_m_s2 * path_B.dot(q.C_BE.col(2));
    const double canopy_accel = (-pq.drag_N - chute.mass_kg * q.gravity_m_s2 * pq.sin_path_angle) /
                                (chute.mass_kg + pq.added_mass_kg);
    p.taut = payload_accel > canopy_accel;
  }
  double ParachuteSpeed(const double* y, int index) const override {
    return std::abs(y[L1::ParachuteSpeed(index)]);
  }

  int SwitchCount(const physics::ParachuteMode& mode, int) const override {
    return mode.active() ? 1 : 0;
  }
  void PrepareSwitches(double, const double* y, const physics::Sm1Mode& mode) override {
    switch_y_ = y;
    switch_mode_ = &mode;
    switch_v_air_B_m_s_ = model_->AirVelocityB(y);
    switch_airspeed_m_s_ = switch_v_air_B_m_s_.norm();
    switch_C_B_state_ = physics::Sm1Model::StateFrameToBody(y);
  }
  // The root function of a riser, offset by a hysteresis band towards the flag's side: a slack
  // riser is watched for its stretch rising through +band, a taut one for its force falling
  // through -band (in metres of stretch). The function therefore never starts at exactly zero
  // (at a snatch, delta = 0 on the switching surface), where IDA stops watching it until it has
  // moved away and then takes its first sign as the reference: a slack riser that starts to
  // stretch at once would never be seen to load (MODEL.md, "Riser"). After a switch it starts
  // 2 bands away from zero on the new side, so the same root is never found again.
  double Switch(int index, int) const override {
    const bool taut = switch_mode_->parachutes[static_cast<size_t>(index)].taut;
    return RawSwitch(index) + (taut ? kSwitchBand_m : -kSwitchBand_m);
  }
  bool SwitchTaut(const physics::ParachuteMode& mode, int) const override { return mode.taut; }
  void SetSwitchTaut(physics::ParachuteMode* mode, int, bool taut) const override {
    mode->taut = taut;
  }
  // A flag plainly contradicted by the state (a slack riser stretched by more than the band, a
  // taut one pushing), e.g. after a restart that moved a state: set it right.
  bool MakeSwitchesConsistent(double t, const double* y, physics::Sm1Mode* mode) override {
    PrepareSwitches(t, y, *mode);
    bool changed = false;
    for (size_t i = 0; i < mode->parachutes.size(); ++i) {
      physics::ParachuteMode& p = mode->parachutes[i];
      if (!p.active()) continue;
      if (PlainlyInconsistent(p.taut, RawSwitch(static_cast<int>(i)))) {
        p.taut = !p.taut;
        changed = true;
      }
    }
    return changed;
  }
  bool ObservedSwitchesConsistent(const physics::Sm1Mode& mode) const override {
    for (size_t i = 0; i < mode.parachutes.size(); ++i) {
      const physics::ParachuteMode& p = mode.parachutes[i];
      if (!p.active()) continue;
      const physics::ParachuteQuantities& pq = scratch_.parachutes[i];
      const double g = physics::RiserSwitchFunction(p.stiffness_N_m, p.damping_N_s_m,
                                                    pq.elongation_m, pq.elongation_rate_m_s);
      if (PlainlyInconsistent(p.taut, g)) return false;
    }
    return true;
  }

  void Normalize(std::vector<double>* y) const override { NormalizeQuaternionAt(y, L1::kE0); }

  // A parachute that is not active (stowed, released) has the residual y' on its block and
  // nothing reads that block (Sm1Model::ComputeQuantities skips it); with the paper's
  // flight-path direction nothing reads e_R either.
  void FrozenComponents(const physics::Sm1Mode& mode, bool* frozen) const override {
    for (int i = 0; i < model_->layout().parachute_count; ++i) {
      const bool active = mode.parachutes[static_cast<size_t>(i)].active();
      const bool trailing = model_->parameters().parachutes[static_cast<size_t>(i)].direction ==
                            physics::RiserDirection::kTrailing;
      const int first = active ? L1::RiserDirection(i) : L1::Separation(i);
      if (active && trailing) continue;
      for (int k = first; k < L1::Separation(i) + L1::kParachuteSize; ++k) frozen[k] = true;
    }
  }

  void SetWind(const physics::WindProfile& wind) override {
    physics::Sm1Parameters parameters = model_->parameters();
    parameters.wind = wind;
    model_ = std::make_unique<physics::Sm1Model>(std::move(parameters));
  }
  DescentModelState SaveState() const override {
    DescentModelState state;
    state.wind = model_->parameters().wind.samples();
    state.table_watch = table_watch_.Save();
    return state;
  }
  Status RestoreState(const DescentModelState& state) override {
    if (state.gusts) return InvalidArgumentError("a gust field, but SM1 has none");
    if (!SameWind(model_->parameters().wind.samples(), state.wind)) {
      SetWind(physics::WindProfile(state.wind));
    }
    return table_watch_.Restore(state.table_watch);
  }

 private:
  // Far below any real stretch (0.1 N on the ARD drogue's riser), far above the rounding of a
  // located root.
  static constexpr double kSwitchBand_m = 0;
  static bool PlainlyInconsistent(bool taut, double raw_switch_m) {
    return taut ? raw_switch_m < -kSwitchBand_m : raw_switch_m > kSwitchBand_m;
  }
  // min(delta, F_lin / k) at the point PrepareSwitches was given.
  double RawSwitch(int index) const {
    const physics::ParachuteMode& p = switch_mode_->parachutes[static_cast<size_t>(index)];
    const double stretch_m =
        switch_y_[L1::Separation(index)] -
        mission_.parachutes[static_cast<size_t>(index)].suspension.unstretched_length_m;
    const Eigen::Vector3d direction_B = model_->RiserDirectionB(
        index, switch_y_, switch_C_B_state_, switch_v_air_B_m_s_, switch_airspeed_m_s_);
    const double stretch_rate_m_s =
        model_->RiserEndSpeedM_s(index, direction_B, switch_v_air_B_m_s_, switch_airspeed_m_s_,
                                 Eigen::Map<const Eigen::Vector3d>(switch_y_ + L1::kP),
                                 switch_mode_->mass) -
        switch_y_[L1::ParachuteSpeed(index)];
    return physics::RiserSwitchFunction(p.stiffness_N_m, p.damping_N_s_m, stretch_m,
                                        stretch_rate_m_s);
  }

  const mission::Mission& mission_;
  std::unique_ptr<physics::Sm1Model> model_;
  physics::Sm1Quantities scratch_;
  TableRangeWatch table_watch_;
  const double* switch_y_ = nullptr;
  const physics::Sm1Mode* switch_mode_ = nullptr;
  Eigen::Vector3d switch_v_air_B_m_s_ = Eigen::Vector3d::Zero();
  double switch_airspeed_m_s_ = 0;
  Eigen::Matrix3d switch_C_B_state_ = Eigen::Matrix3d::Identity();
};

// ---- SM2 ------------------------------------------------------------------------------------

class Sm2Descent final : public DescentModel {
 public:
  Sm2Descent(const mission::Mission& mission, physics::Sm2Parameters parameters)
      : mission_(mission),
        model_(std::make_unique<physics::Sm2Model>(std::move(parameters))),
        table_watch_(mission.vehicle.aero) {}

  ModelKind kind() const override { return ModelKind::kSm2; }
  int size() const override { return model_->layout().size(); }

  void Residual(double t, const double* y, const double* yp, const physics::Sm1Mode& mode,
                double* r) override {
    model_->Residual(t, y, yp, mode, &scratch_, r);
  }
  // With a gust field every part of a column depends on the payload's path: IDA's own
  // difference quotients then.
  bool HasColumnResiduals() const override { return !model_->parameters().gusts; }
  void BeginColumns(double t, const double* y, const physics::Sm1Mode& mode) override {
    model_->BeginColumns(t, y, mode, &columns_);
  }
  void ColumnResidual(double t, const double* y, const double* yp, const physics::Sm1Mode& mode,
                      int j, double* r) override {
    model_->ColumnResidual(t, y, yp, mode, j, &columns_, r);
  }

  const physics::Sm1Quantities& Observe(double t, const double* y,
                                        const physics::Sm1Mode& mode) override {
    model_->ComputeQuantities(t, y, mode, &scratch_);
    physics::Sm1Model::CompleteOutputAngles(&scratch_.payload);
    scratch_.payload.alpha_rad =
        physics::Sm1Model::PitchPlaneAlphaRad(scratch_.payload.v_air_B_m_s);
    // SM2 looks the payload's table up at the total angle of attack (sm2.cc), which
    // ComputeQuantities kept.
    if (scratch_.payload.airspeed_m_s > 0) {
      table_watch_.Watch(t, scratch_.payload.table_alpha_rad, "total");
    }
    return scratch_.payload;
  }
  std::vector<std::string> Warnings() const override { return table_watch_.Warnings(); }
  void CompleteSample(const double* /*y*/, const physics::Sm1Mode& mode, Sample* s) const override {
    for (size_t i = 0; i < s->parachutes.size() && i < scratch_.canopies.size(); ++i) {
      ParachuteSample& out = s->parachutes[i];
      out.has_canopy_attitude = true;
      if (!mode.parachutes[i].active()) {
        // Stowed or released: no canopy to describe (the sample object is reused).
        out.canopy_alpha_deg = out.canopy_roll_deg = out.canopy_pitch_deg = 0;
        out.canopy_yaw_deg = out.bridle_force_N = 0;
        continue;
      }
      const physics::Sm2CanopyQuantities& c = scratch_.canopies[i];
      // The total angle of attack of the canopy's axis (with a trim offset, not the one its
      // aerodynamics see).
      out.canopy_alpha_deg =
          c.airspeed_m_s > 0 ? physics::FastAtan2(std::sqrt(c.v_air_C_m_s[1] * c.v_air_C_m_s[1] +
                                                            c.v_air_C_m_s[2] * c.v_air_C_m_s[2]),
                                                  c.v_air_C_m_s[0]) *
                                   kRadToDeg
                             : 0.0;
      // C_CE was made by Observe from this y's quaternion, normalised: its angles are
      // EulerFromQuaternion's (to rounding).
      const Eigen::Vector3d euler = physics::EulerFromEarthToBody(c.C_CE);
      out.canopy_roll_deg = euler[0] * kRadToDeg;
      out.canopy_pitch_deg = euler[1] * kRadToDeg;
      out.canopy_yaw_deg = euler[2] * kRadToDeg;
      double bridles_N = 0;
      for (size_t k = 1; k < c.elements.size(); ++k) bridles_N += c.elements[k].tension_N;
      out.bridle_force_N = bridles_N;
    }
  }
  double StrainLength(int index) const override {
    return model_->parameters().parachutes[static_cast<size_t>(index)].suspension.riser_length_m;
  }

  void InitializeAtSnatch(double /*t*/, std::vector<double>* y, physics::Sm1Mode* mode, int index,
                          double deficit_m_s) override {
    physics::ParachuteMode& p = mode->parachutes[static_cast<size_t>(index)];
    // With a deployment deficit the elements load at once: all taut, exactly at rest length.
    // Without one, all start slack by a millimetre and load when the canopy falls behind (a
    // root function starting exactly at zero would not be watched by IDA).
    const bool taut = deficit_m_s > 0;
    model_->InitializeAtLineStretch(y->data(), *mode, index, deficit_m_s, taut ? 0.0 : 1e-3);
    p.taut_elements = 0;
    if (taut) {
      for (int e = 0; e < 1 + p.bridles_left; ++e) physics::Sm2Model::SetElementTaut(&p, e, true);
    }
    p.taut = taut;
  }
  double ParachuteSpeed(const double* y, int index) const override {
    return Eigen::Map<const Eigen::Vector3d>(y + L2::Base(index) + L2::kCanopyVelocity).norm();
  }

  int SwitchCount(const physics::ParachuteMode& mode, int) const override {
    return mode.active() ? 1 + mode.bridles_left : 0;
  }
  void PrepareSwitches(double t, const double* y, const physics::Sm1Mode& mode) override {
    model_->ComputeSuspension(t, y, mode, &switch_scratch_);
  }
  double Switch(int index, int element) const override {
    return switch_scratch_.canopies[static_cast<size_t>(index)]
        .elements[static_cast<size_t>(element)]
        .switch_value;
  }
  bool SwitchTaut(const physics::ParachuteMode& mode, int element) const override {
    return physics::Sm2Model::ElementTaut(mode, element);
  }
  void SetSwitchTaut(physics::ParachuteMode* mode, int element, bool taut) const override {
    physics::Sm2Model::SetElementTaut(mode, element, taut);
    mode->taut = physics::Sm2Model::ElementTaut(*mode, physics::kRiserElement);
  }

  // The massless joint's velocity, and with it every element's elongation rate, depends on
  // which elements are taut: switching one can leave another inconsistent (slack but
  // stretching, or taut but pushing) with its switch function already past zero, where the
  // integrator's root finding would never see it. Settle the flags by repeated passes (the
  // joint's balance is a small linear complementarity problem; a few passes settle it).
  bool MakeSwitchesConsistent(double t, const double* y, physics::Sm1Mode* mode) override {
    bool changed_any = false;
    for (int pass = 0; pass < 8; ++pass) {
      PrepareSwitches(t, y, *mode);
      bool changed = false;
      for (size_t i = 0; i < mode->parachutes.size(); ++i) {
        physics::ParachuteMode& p = mode->parachutes[i];
        for (int e = 0; e < SwitchCount(p, static_cast<int>(i)); ++e) {
          const bool taut = physics::Sm2Model::ElementTaut(p, e);
          if (PlainlyInconsistent(taut, Switch(static_cast<int>(i), e))) {
            SetSwitchTaut(&p, e, !taut);
            changed = true;
          }
        }
      }
      if (!changed) break;
      changed_any = true;
    }
    return changed_any;
  }
  bool ObservedSwitchesConsistent(const physics::Sm1Mode& mode) const override {
    for (size_t i = 0; i < mode.parachutes.size(); ++i) {
      const physics::ParachuteMode& p = mode.parachutes[i];
      for (int e = 0; e < SwitchCount(p, static_cast<int>(i)); ++e) {
        const double g = scratch_.canopies[i].elements[static_cast<size_t>(e)].switch_value;
        if (PlainlyInconsistent(physics::Sm2Model::ElementTaut(p, e), g)) return false;
      }
    }
    return true;
  }

  // A parachute that is not active (stowed, released) has the residual y' on its block and
  // nothing else reads that block (Sm2Model::ComputeCanopy returns early).
  void FrozenComponents(const physics::Sm1Mode& mode, bool* frozen) const override {
    for (int i = 0; i < model_->layout().parachute_count; ++i) {
      if (mode.parachutes[static_cast<size_t>(i)].active()) continue;
      for (int k = 0; k < L2::kParachuteSize; ++k) frozen[L2::Base(i) + k] = true;
    }
  }

  // The riser-bridle joints of the open parachutes: massless, held in force balance by their
  // elements' stiff spring-dampers (MODEL.md, "SM2", item 5). A joint's position is a
  // quasi-static function of the payload's and canopy's states; its error shows in the element
  // tensions, and so in those states, which the error test controls. Testing the joint as well
  // made the joint, not the bodies, set the step size under the mains after the bridle cut (more
  // than half of the steps); without it, the same ARD run takes 18 % fewer steps, and its loads and
  // attitudes differ from a run at rtol = atol = 1e-10 by as much as before (bench/README.md).
  void ExcludedFromErrorTest(const physics::Sm1Mode& mode, bool* excluded) const override {
    for (int i = 0; i < model_->layout().parachute_count; ++i) {
      if (!mode.parachutes[static_cast<size_t>(i)].active()) continue;
      for (int k = 0; k < 3; ++k) excluded[L2::Base(i) + L2::kJointPosition + k] = true;
    }
  }

  void Normalize(std::vector<double>* y) const override {
    NormalizeQuaternionAt(y, L1::kE0);
    for (int i = 0; i < model_->layout().parachute_count; ++i) {
      const int at = L2::Base(i) + L2::kCanopyQuaternion;
      // A stowed canopy's block is all zeros until its snatch.
      if (Eigen::Map<Eigen::Vector4d>(y->data() + at).norm() > 0) NormalizeQuaternionAt(y, at);
    }
  }
  void SetWind(const physics::WindProfile& wind) override {
    physics::Sm2Parameters parameters = model_->parameters();
    parameters.payload.wind = wind;
    model_ = std::make_unique<physics::Sm2Model>(std::move(parameters));
  }
  DescentModelState SaveState() const override {
    DescentModelState state;
    state.wind = model_->parameters().payload.wind.samples();
    state.table_watch = table_watch_.Save();
    if (const auto& gusts = model_->parameters().gusts) state.gusts = gusts->state();
    return state;
  }
  Status RestoreState(const DescentModelState& state) override {
    const std::shared_ptr<physics::GustField>& gusts = model_->parameters().gusts;
    if (static_cast<bool>(gusts) != state.gusts.has_value()) {
      return InvalidArgumentError(gusts ? "no gust field, but this mission's SM2 has turbulence"
                                        : "a gust field, but this mission's SM2 has no turbulence");
    }
    if (gusts) {
      if (state.gusts->samples.size() > physics::GustField::kMaxSamples) {
        return InvalidArgumentError("more gust samples than a gust field holds");
      }
      gusts->set_state(*state.gusts);
    }
    if (!SameWind(model_->parameters().payload.wind.samples(), state.wind)) {
      SetWind(physics::WindProfile(state.wind));
    }
    return table_watch_.Restore(state.table_watch);
  }

 private:
  // A slack element stretching or a taut one pushing, by more than root-location noise (far
  // below any real stretch).
  static bool PlainlyInconsistent(bool taut, double switch_value) {
    constexpr double kTolerance_m = 1e-7;
    return taut ? switch_value < -kTolerance_m : switch_value > kTolerance_m;
  }
  const mission::Mission& mission_;
  std::unique_ptr<physics::Sm2Model> model_;
  physics::Sm2Quantities scratch_;
  TableRangeWatch table_watch_;
  physics::Sm2Columns columns_;  // the iteration matrix's columns (BeginColumns)
  physics::Sm2Quantities switch_scratch_;
};

}  // namespace

const char* ModelName(ModelKind kind) { return kind == ModelKind::kSm2 ? "sm2" : "sm1"; }

std::vector<std::string> ModelNames() {
  return {ModelName(ModelKind::kSm1), ModelName(ModelKind::kSm2)};
}

StatusOr<ModelKind> ParseModelName(const std::string& name) {
  for (ModelKind kind : {ModelKind::kSm1, ModelKind::kSm2}) {
    if (name == ModelName(kind)) return kind;
  }
  std::string allowed;
  for (const std::string& n : ModelNames()) allowed += (allowed.empty() ? "" : ", ") + n;
  return InvalidArgumentError("unknown model '" + name + "' (allowed: " + allowed + ")");
}

StatusOr<std::unique_ptr<DescentModel>> MakeDescentModel(ModelKind kind,
                                                         const mission::Mission& mission) {
  if (kind == ModelKind::kSm1) {
    return std::unique_ptr<DescentModel>(std::make_unique<Sm1Descent>(mission));
  }
  StatusOr<physics::Sm2Parameters> parameters = MakeSm2Parameters(mission);
  if (!parameters.ok()) return parameters.status();
  return std::unique_ptr<DescentModel>(
      std::make_unique<Sm2Descent>(mission, std::move(parameters).value()));
}

}  // namespace parasim::sim
