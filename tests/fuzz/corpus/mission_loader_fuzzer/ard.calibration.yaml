# Calibration of the ARD reference mission to the published descent sequence (Guglieri 2012,
# table 1): the altitudes at the five timed events after mortar fire. Each event is paired with
# the one estimated parameter that mostly sets its altitude. Run:
#   parasim calibrate config/missions/ard.calibration.yaml
mission: ard.yaml
tolerance_m: 0.02
max_sweeps: 12
targets:
  - {event: drogue_snatch,  altitude_m: 13430, parameter: initial_state.airspeed_m_s}
  - {event: drogue_disreef, altitude_m: 12546, parameter: "parachutes.drogue.stages[0].fraction"}
  - {event: main_snatch,    altitude_m: 6364,  parameter: parachutes.drogue.drag_area_m2}
  - {event: main_stage2,    altitude_m: 6092,  parameter: "parachutes.main.stages[0].fraction"}
  - {event: main_stage3,    altitude_m: 5950,  parameter: "parachutes.main.stages[1].fraction"}
