# A dispersion campaign of the ARD reference mission (docs/campaign.md). Every sigma and range is
# an estimate [E] of the uncertainty a pre-flight analysis would carry, not a published value.
#   parasim campaign config/campaigns/ard_dispersions.yaml --out out/ard-campaign
mission: ../missions/ard.yaml
runs: 200
seed: 20261224
dispersions:
  - path: vehicle.mass.mass_kg                       # [E] +-1 % (1 sigma)
    normal: {sigma: 27}
  - path: "vehicle.mass.cg_m[2]"                     # [E] CG offset, +-5 mm, with the mass
    normal: {sigma: 0.005}
  - path: initial_state.airspeed_m_s                 # [E] speed at mortar fire
    normal: {sigma: 5, truncate_sigma: 3}
  - path: initial_state.flight_path_angle_deg        # [E]
    uniform: {min: -3, max: 3}
  - path: initial_state.heading_deg                  # [E] the ballistic path's azimuth
    normal: {sigma: 3}
  - path: parachutes.drogue.drag_area_m2             # [E] +-5 %, drag areas
    normal: {sigma: 0.05, relative: true, truncate_sigma: 3}
  - path: parachutes.main.drag_coefficient
    normal: {sigma: 0.05, relative: true, truncate_sigma: 3}
  - path: "parachutes.main.stages[0].fraction"       # [E] reefing
    triangular: {min: -0.01, mode: 0, max: 0.01}
  - path: vehicle.aerodynamics.scale.CX              # [E] the synthetic table's axial force
    normal: {sigma: 0.05, truncate_sigma: 3}
  - path: vehicle.aerodynamics.scale.CMq             # [E] its pitch damping, poorly known
    uniform: {min: -0.5, max: 0.5}
  - path: events.main_snatch.at.time_s               # [E] event timing
    uniform: {min: -0.3, max: 0.3}
correlations:
  - {between: [vehicle.mass.mass_kg, "vehicle.mass.cg_m[2]"], rho: 0.5}
