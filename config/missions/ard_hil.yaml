# The ARD reference mission for hardware in the loop (docs/hil.md): config/missions/ard.yaml
# with the deployment events taken out of the timeline and put under a flight computer's control.
# Everything but `name`, `events`, `sensors` and `pyros` is ard.yaml's, line for line
# (tests/mission/mission_loader_test.cc checks it). The flight computer
# (client_examples/flight_computer.cc) reads the sensors below and fires the pyro channels; the
# timeline keeps only what no pyro does: the mass changes, at the published times.
name: ARD-HIL

environment:
  atmosphere: {model: us1976}            # U.S. Standard Atmosphere 1976
  gravity: {model: constant, g0_m_s2: 9.80665}

vehicle:
  name: ARD capsule (70 % Apollo shape)
  mass:
    mass_kg: 2716                        # [P] mass released onto the ballistic path
    # [E] Apollo values scaled by m d^2 (ARD.md)
    inertia_kg_m2: {Ixx: 1970, Iyy: 1750, Izz: 1570}
    # [E] x = 0.29 d from the heat-shield nose, z = +0.04 d (Apollo analogue; the offset gives the
    # trim angle of about 167 deg with the synthetic table)
    cg_m: [0.812, 0, 0.112]
  aerodynamics:
    reference_diameter_m: 2.8            # [P] maximum diameter d
    reference_cg_m: [0.812, 0, 0]        # [E] the synthetic table is given on the axis at x_cg
    table: ../aero/ard_capsule.csv       # [E] synthetic, fitted to published Apollo trim points
    scale: {CX: 1, CZ: 1, CM: 1, CMq: 1}  # factors on the table (1: as is), for campaigns to disperse

parachutes:
  - name: drogue
    canopy_count: 1
    nominal_diameter_m: 5.8              # [P] conical ribbon, S0 = 26.42 m^2 [D]
    drag_area_m2: 17.2093                # [C] full C_D S, to the altitude at main snatch (C_D0 0.65)
    wake_efficiency: 0.72                # [P] 0.70-0.75 in the payload wake (paper)
    porosity: 0.2                        # [P] the paper's value
    inflated_radius_m: 1.95              # [E] inflated diameter ~0.67 D0 (ribbon canopies, Knacke)
    inflated_height_m: 1.2               # [E] ellipsoid third semi-axis ~0.6 R
    mass_kg: 20                          # [E] canopy, lines and riser
    stages:
      - {fraction: 0.850724, exponent: 2}  # [C] fraction: to the altitude at drogue disreef; fill time: Knacke
      - {fraction: 0.149276, exponent: 2.5}  # [D] 1 - stage 1; exponent [P] 2.5 for the last stage
    suspension:
      unstretched_length_m: 25           # [E] lines ~1.9 D0 plus riser
      riser_stiffness_N_m: 1.0e5         # [E] textile riser, EA ~ 2.5 MN over 25 m
      bridle_stiffness_N_m: 2.0e5        # [E] short bridles
      bridle_count: 3                    # [P] ARD's three-point bridle
      damping_ratio: 0.3                 # [E] nominal zeta of eq. 3
      attachment_m: [2.05, 0, 0]         # [P] the apex: capsule height 2.05 m on the axis
    sm2:                                 # SM2 only (docs/mission-format.md, "sm2")
      aero_table: ../aero/drogue_conical_ribbon.csv  # shape [P] C_T0, [E] the rest
      lines_length_m: 9.0                # [E] canopy centre to confluence, lines ~1.9 D0 at a cone
      bridle_length_m: 2.0               # [E] the riser takes 25 - 9 - 2 = 14 m
      # [E] three points on the back cover, 120 deg apart, 0.35 m off the axis
      bridle_attachments_m: [[1.85, 0, -0.35], [1.85, 0.303, 0.175], [1.85, -0.303, 0.175]]
      # [E] twist of riser and bridles about the riser axis (docs/sm1-vs-sm2.md, "Torsion"):
      # a 50 mm strap's tension stiffness T b^2 / (12 l) plus 50 N m/rad for the harness, damping
      # ratio ~0.3 of the twist mode with the canopy (I_eff ~ 50 kg m^2)
      torsion: {riser_width_m: 0.05, stiffness_N_m_rad: 50, damping_N_m_s_rad: 30}
  - name: main
    canopy_count: 3                      # [P] cluster of three
    nominal_diameter_m: 22.9             # [P] polyconical slotted, S0 = 411.9 m^2 each [D]
    drag_coefficient: 0.72               # [E] C_D0 0.55-0.80; cluster C_D S ~ 800 m^2 with 0.9
    cluster_efficiency: 0.9              # [E] ARD.md
    wake_efficiency: 1.0                 # [P] mains are outside the payload wake
    porosity: 0.2                        # [P]
    inflated_radius_m: 7.7               # [E] inflated diameter ~0.67 D0
    inflated_height_m: 4.6               # [E] ~0.6 R
    mass_kg: 90                          # [E] three canopies with lines and risers
    stages:
      - {fraction: 0.156013, exponent: 2}  # [C] to the altitude at main stage 2
      - {fraction: 0.355743, exponent: 2}  # [C] to the altitude at main stage 3
      - {fraction: 0.488244, exponent: 2.5}  # [D] 1 - the others
    suspension:
      unstretched_length_m: 50           # [E] lines ~1.1 D0 plus riser
      riser_stiffness_N_m: 2.0e5         # [E]
      bridle_stiffness_N_m: 4.0e5        # [E]
      bridle_count: 3                    # [P] one of them is cut at 5360 m
      damping_ratio: 0.3                 # [E]
      attachment_m: [2.05, 0, 0]         # [P] the apex
    sm2:
      aero_table: ../aero/main_slotted.csv  # shape [P] C_T0, [E] the rest
      lines_length_m: 22.0               # [E] lines ~1.1 D0 at the canopy's cone
      bridle_length_m: 3.0               # [E] the riser takes 50 - 22 - 3 = 25 m
      # [E] three points 120 deg apart, 0.5 m off the axis; the last is the one cut at 5360 m
      bridle_attachments_m: [[1.85, 0, -0.5], [1.85, 0.433, 0.25], [1.85, -0.433, 0.25]]
      # [E] as the drogue's, 100 mm strap; damping ratio ~0.3 with I_eff ~ 1660 kg m^2
      torsion: {riser_width_m: 0.1, stiffness_N_m_rad: 200, damping_N_m_s_rad: 350}
      # [E] the three canopies, centres ~8.9 m off the axis, resist the cluster's spin as they
      # resist a cross-flow: C_lp ~ -(8.9 / 39.7)^2 (C_T0 + C_N_alpha ~ 1.3) (docs/sm1-vs-sm2.md)
      spin_damping_coefficient: -0.065

events:
  - name: mortar_fire_mark                # [P] t = 0 at 13994 m: the flight computer's trigger
    at: {time_s: 0}                       # comes at once (dynamic pressure already below it)
  - name: cover_separation               # [P] 13666 m
    at: {altitude_m: 13666}
    actions:
      - mass: {mass_kg: 2700}            # [E] back cover ~16 kg
  - name: drogue_out_of_bag              # [P] 3.34 s: the drogue leaves its bag
    at: {time_s: 3.34}
    actions:
      - mass: {mass_kg: 2680}            # [E]
  - name: mains_out_of_bags              # [P] 82.30 s
    at: {time_s: 82.30}
    actions:
      - mass: {mass_kg: 2590}            # [E]

# The flight computer's inputs (docs/hil.md, "Sensor models"). [E] values of a tactical-grade
# MEMS IMU and an aviation static-pressure sensor.
sensors:
  - name: imu
    type: imu
    rate_hz: 100
    seed: 18
    position_m: [1.2, 0.0, 0.15]         # [E] on the equipment deck, off the CG
    orientation_deg: [0, 0, 0]
    accelerometer:
      bias_m_s2: [0.02, -0.01, 0.015]
      scale_factor: [3.0e-4, -2.0e-4, 1.0e-4]
      misalignment_rad: [2.0e-4, -1.0e-4, 3.0e-4]
      noise_m_s2_per_rt_hz: 6.0e-4       # 60 ug/rt(Hz)
      bias_walk_m_s3_per_rt_hz: 1.0e-5
      range_m_s2: 156.9                  # +-16 g
      resolution_m_s2: 4.8e-3            # 16-bit over +-16 g
    gyroscope:
      bias_rad_s: [1.0e-4, -5.0e-5, 8.0e-5]
      scale_factor: [2.0e-4, 2.0e-4, -1.0e-4]
      noise_rad_s_per_rt_hz: 8.7e-5      # 0.3 deg/rt(h) ARW
      bias_walk_rad_s2_per_rt_hz: 1.0e-6
      range_rad_s: 8.7                   # +-500 deg/s
      resolution_rad_s: 2.7e-4
  - name: baro
    type: barometer
    rate_hz: 50
    seed: 19
    time_constant_s: 0.05                # [E] port and tubing
    noise_Pa: 2.0
    bias_Pa: 0.0
    resolution_Pa: 0.5
  - name: gnss
    type: gnss
    rate_hz: 10
    seed: 20
    latency_s: 0.1
    position_noise_m: [1.5, 1.5, 3.0]
    velocity_noise_m_s: 0.1

# The recovery system's pyrotechnic and discrete channels, each with its device's delay: a channel
# fired at t acts at t + delay_s. Delays from the published sequence.
pyros:
  - name: mortar                         # [P] mortar fire to drogue line stretch: 3.34 s
    delay_s: 3.34
    actions: [{snatch: drogue}]
  - name: drogue_reefing_cutters         # [E] pyrotechnic cutters: 10 ms function time
    delay_s: 0.01
    actions: [{disreef: drogue}]
  - name: drogue_bridle_cutters          # [P] the drogue is released by cutting its 3 bridles
    delay_s: 0.01
    actions: [{bridle_cut: {parachute: drogue, count: 3}}]
  - name: main_mortar                    # [P] drogue release (80.98 s) to main snatch (82.30 s)
    delay_s: 1.32
    actions: [{snatch: main}]
  - name: main_reefing_cutters_1         # [E]
    delay_s: 0.01
    actions: [{disreef: main}]
  - name: main_reefing_cutters_2         # [E]
    delay_s: 0.01
    actions: [{disreef: main}]
  - name: main_bridle_cutter             # [P] one of the three main bridles at 5360 m
    delay_s: 0.01
    actions: [{bridle_cut: {parachute: main, count: 1}}]
  - name: riser_release                  # [E] releases the mains at splashdown
    delay_s: 0.01
    actions: [{release: main}]

sm2:
  # [C] SM2's own calibration to the same published sequence (its capsule hangs near its trim
  # under the drogue where SM1's swings, so SM1's values put the drogue release after the main
  # snatch); SM1 ignores it. Reproduce with
  # `parasim calibrate config/missions/ard.sm2.calibration.yaml`.
  calibration:
    initial_state.airspeed_m_s: 170.135                 # to the altitude at drogue snatch
    "parachutes.drogue.stages[0].fraction": 0.854229    # to the altitude at drogue disreef
    parachutes.drogue.drag_area_m2: 17.2341             # to the altitude at main snatch
    "parachutes.main.stages[0].fraction": 0.156986      # to the altitude at main stage 2
    "parachutes.main.stages[1].fraction": 0.352069      # to the altitude at main stage 3

initial_state:
  altitude_m: 13994                      # [P] at mortar fire
  airspeed_m_s: 170.135                      # [C] to the altitude at drogue snatch (published 150-200)
  flight_path_angle_deg: -75             # [E] published 60-90 deg below the horizon
  heading_deg: 0
  angle_of_attack_deg: 167               # [E] near the trim of the synthetic table
  body_rates_rad_s: [0, 0, 0]

integrator:
  relative_tolerance: 1.0e-7             # [P] the paper's DASSL settings
  absolute_tolerance: 1.0e-7
  output_interval_s: 0.01                # 100 Hz time history
  restart_step_s: 1.0e-4                 # first step after each event: below the 7e-4 to 4e-2 s
                                         # IDA's steps settle at after this mission's restarts,
                                         # far above its own estimate (4e-8 to 6e-7 s)
  max_time_s: 3600
  ground_altitude_m: 0                   # splashdown
