// Frozen Dryden turbulence along the air-relative path (SM2 turbulence): a gust field that the SM2
// residual can evaluate at any trial state, smooth and reproducible.
//
// Why a field and not a time series. The DAE integrator evaluates the residual at trial times and
// steps back after failed steps, so the gust must be a function of the state, not of the order of
// the calls. Taylor's frozen-field hypothesis makes it one: [8785C] 3.7 gives the Dryden spectra
// in the spatial frequency Omega (rad per unit length) of a field frozen in the air, and the
// vehicle meets that field along its air-relative path, whose length s is a state of the model
// (monotonically increasing while the system moves through the air).
//
// References (the Dryden forms and scales, see dryden.h)
//   [8785C] MIL-F-8785C, Flying Qualities of Piloted Airplanes, 1980, 3.7.
//   [1797]  MIL-HDBK-1797, Flying Qualities of Piloted Aircraft, 1997, 4.9.
//   [CR]    E. Catmull, R. Rom, "A class of local interpolating splines", Computer Aided Geometric
//           Design, Academic Press, 1974: the interpolating cubic with central-difference tangents.
//
// Grid. Sample k is the gust at s_k = k ds. The samples are DrydenTurbulence's sequence for
// dt_s = ds and airspeed 1 m/s: the pole a = V / L becomes 1 / L per metre and the step factor
// exp(-a dt) = exp(-ds / L), so the sequence has the spatial autocorrelations
//   R_u(xi) = sigma_u^2 exp(-|xi| / L_u),
//   R_v(xi) = sigma_v^2 exp(-|xi| / L_v) (1 - |xi| / (2 L_v))
// in the separation xi (m), exactly: the temporal forms of dryden.h at V = 1 with tau read as
// metres. Their spatial spectra, in the wavenumber Omega (rad/m), are the temporal ones at V = 1:
//   Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2), Phi_v as in dryden.h. Sampling
// is exact at the grid points (the filters are discretised exactly), whatever ds / L is.
//
// Interpolation: cubic Hermite on each interval [s_k, s_{k+1}] with the tangents
//   m_k = (g_{k+1} - g_{k-1}) / (2 ds) for k >= 1,  m_0 = (g_1 - g_0) / ds,
// [CR]'s spline: the value and the first derivative are continuous at the grid points (C1, no kinks
// for the integrator's Newton iteration), the second derivative jumps there. It passes through the
// samples. The field between samples is smoother than Dryden's (u has no derivative; the spline
// cuts its spectrum off near the wavenumber pi / ds), so d(gust)/ds grows as ds shrinks, about
// sigma_u sqrt(2 / (L_u ds)) for u. The interpolated field's variance and correlations are those
// of the samples to O(ds / L), so the spacing must be well below the smallest scale length met in
// the run: 533 m aloft, but the low-altitude L_w = h falls to 10 ft = 3.05 m at the ground (held
// below 10 ft), where ds = 1 m is coarse; use a finer spacing if the last metres matter.
//
// Lazy generation and altitude. Samples are generated in order, when a query first needs them (the
// interval [s_k, s_{k+1}] needs samples k - 1 .. k + 2), and never regenerated or discarded. The
// intensities and scale lengths of sample k are those at the altitude passed to the query that
// generated it (sample k + 2 is made with the altitude of a point up to 2 ds behind it; for
// ds = 1 m a negligible lag). So the field is a function of s alone once generated: a query that
// revisits s (a retried step) gets the same value whatever altitude it passes. For a given run it
// is reproducible because the integrator is deterministic; at a fixed altitude (one set of scales)
// it does not depend on the order of the queries at all. A change of altitude between samples keeps
// the unit-variance filter states stationary (dryden.h), so sigma(h) holds at every sample.
//
// Components and frame (NED, m/s). The handbook's u is along the mean flight path and v, w across
// it. For the near-vertical descent of a capsule under parachutes the mean path is down, so
//   gust_NED = (north, east, down) = (w_g, v_g, u_g):
// u (longitudinal correlation) is taken as down, v as east, w as north. This is an approximation
// for air-relative flight-path angles near -90 deg, where the longitudinal direction is vertical;
// for shallower paths the assignment is not rotated with the path. Above 2000 ft the three
// components have the same sigma and L, so only the longitudinal/transverse forms differ and the
// horizontal orientation is immaterial. Below 2000 ft the handbook's low-altitude model is not
// isotropic and is written for horizontal flight: its w_g (vertical, L_w = h, sigma_w = 0.1 W_20)
// here becomes the north component and its u_g scales (L_u, sigma_u) the vertical one, so close to
// the ground the north and east components differ statistically. The field is not rotated by the
// mean wind (dryden.h's W frame): the gust is relative to the air mass along the path.
//
// Guards. A non-finite path gives a zero gust and generates nothing; a negative path is clamped to
// 0 (the field is held at its value at s = 0, derivative zero). The grid holds at most kMaxSamples
// samples (24 bytes each: 100 MB; 4194 km of path at ds = 1 m); a finite path beyond it is clamped
// to the last point the grid can cover (value held, derivative zero) and counted, so a wild trial
// state can neither allocate without bound nor abort the simulation. A non-finite altitude where
// new samples are needed gives a zero gust and generates nothing. Both are counted in
// invalid_queries() / clamped_queries() for the caller to report.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "physics/dryden.h"

namespace parasim::physics {

struct GustFieldParameters {
  DrydenParameters dryden;       ///< intensities, seed
  double spacing_m = 1.0;        ///< ds of the grid along the path (well below the smallest L)
  double ground_altitude_m = 0;  ///< heights above ground = altitude - this
};

/// One realisation of frozen Dryden turbulence along the air-relative path (header comment).
/// A value type: copy it to fork a realisation. One per simulation; not thread-safe.
class GustField {
 public:
  /// Capacity of the grid in samples (guards, header comment).
  static constexpr std::size_t kMaxSamples = std::size_t{1} << 22;

  /// spacing_m finite and > 0, ground_altitude_m finite, dryden as DrydenTurbulence demands (the
  /// mission loader validates user input; violations here abort).
  explicit GustField(const GustFieldParameters& p);

  /// Gust velocity, NED (m/s), at air-relative path length path_m (>= 0; negative clamps to 0).
  /// altitude_m is used only for samples generated by this call. C1 in path_m.
  Eigen::Vector3d GustNed(double path_m, double altitude_m);
  /// Its derivative d(gust)/d(path) (1/s): the gust rate is this times ds/dt, the airspeed.
  Eigen::Vector3d GustNedDerivative(double path_m, double altitude_m);

  std::size_t samples_generated() const { return samples_.size(); }
  /// Queries answered with zero: non-finite path, or non-finite altitude where samples were due.
  std::size_t invalid_queries() const { return invalid_queries_; }
  /// Queries beyond the grid's capacity, answered at its last point.
  std::size_t clamped_queries() const { return clamped_queries_; }
  const GustFieldParameters& parameters() const { return params_; }

  /// What a run has made of the field so far: the samples generated (with the altitudes they
  /// were made at, they are not a function of the seed alone), the generator's state and the
  /// counters. set_state on a field made with the same parameters continues the one state() was
  /// read of exactly (a checkpoint); it aborts if the samples exceed kMaxSamples (callers check).
  struct State {
    DrydenTurbulence::State turbulence;
    std::vector<Eigen::Vector3d> samples;
    std::size_t invalid_queries = 0;
    std::size_t clamped_queries = 0;
  };
  State state() const {
    return {turbulence_.state(), samples_, invalid_queries_, clamped_queries_};
  }
  void set_state(const State& state);

 private:
  // Where a query falls: interval k, position t in [0, 1), or why it has no interval.
  struct Location {
    enum class Kind { kInterval, kHeld, kInvalid } kind = Kind::kInvalid;
    std::size_t k = 0;
    double t = 0;
  };
  Location Locate(double path_m, double altitude_m);
  // Generates samples in order until there are `count` of them.
  void Extend(std::size_t count, double height_agl_m);
  // Hermite tangent at sample k times ds (needs samples k - 1 .. k + 1).
  Eigen::Vector3d ScaledTangent(std::size_t k) const;

  GustFieldParameters params_;
  DrydenTurbulence turbulence_;
  std::vector<Eigen::Vector3d> samples_;  ///< gust NED (m/s) at s_k = k ds
  std::size_t invalid_queries_ = 0;
  std::size_t clamped_queries_ = 0;
};

}  // namespace parasim::physics
