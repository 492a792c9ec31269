# SM2's own calibration of the ARD reference mission to the same published descent sequence as
# SM1's (ard.calibration.yaml; Guglieri 2012, table 1), with the same pairing of events and
# parameters. The result goes into the mission's top-level `sm2.calibration` map, which SM2 applies
# and SM1 ignores (docs/calibration.md). Run:
#   parasim calibrate config/missions/ard.sm2.calibration.yaml
mission: ard.yaml
model: sm2
tolerance_m: 0.05
max_sweeps: 12
targets:
  - {event: drogue_snatch,  altitude_m: 13430, parameter: initial_state.airspeed_m_s}
  - {event: drogue_disreef, altitude_m: 12546, parameter: "parachutes.drogue.stages[0].fraction"}
  - {event: main_snatch,    altitude_m: 6364,  parameter: parachutes.drogue.drag_area_m2}
  - {event: main_stage2,    altitude_m: 6092,  parameter: "parachutes.main.stages[0].fraction"}
  - {event: main_stage3,    altitude_m: 5950,  parameter: "parachutes.main.stages[1].fraction"}
