# The ARD mission under dispersed winds (docs/campaign.md, "Winds and turbulence"): one of three
# synthetic wind profiles [E] picked per run, scaled and turned about the vertical, with the
# mass and the speed at mortar fire dispersed as in ard_dispersions.yaml.
#   parasim campaign config/campaigns/ard_winds.yaml --out out/ard-winds
mission: ../missions/ard.yaml
runs: 200
seed: 20261225
dispersions:
  - path: wind.profile                               # [E] which day: equally likely
    choice: {files: [winds/westerly_light.csv, winds/westerly_jet.csv, winds/northerly.csv]}
  - path: wind.scale                                 # [E] +-20 % on the whole profile
    normal: {sigma: 0.2, relative: true, truncate_sigma: 3}
  - path: wind.rotation_deg                          # [E] its direction, +-15 deg
    normal: {sigma: 15}
  - path: vehicle.mass.mass_kg                       # [E] as ard_dispersions.yaml
    normal: {sigma: 27}
  - path: initial_state.airspeed_m_s
    normal: {sigma: 5, truncate_sigma: 3}
