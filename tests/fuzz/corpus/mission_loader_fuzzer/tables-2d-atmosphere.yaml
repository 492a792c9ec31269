name: tables
environment:
  atmosphere: {model: table, table: ../../tests/fuzz/tables/atmosphere.csv}
  wind:
    - {altitude_m: 0, north_m_s: 2, east_m_s: -1}
    - {altitude_m: 3000, north_m_s: 8, east_m_s: 3}
vehicle:
  mass: {mass_kg: 100, inertia_kg_m2: {Ixx: 10, Iyy: 12, Izz: 14, Ixz: 1}, cg_m: [0.5, 0, 0]}
  mass_ramps: [{start_altitude_m: 2000, end_altitude_m: 1000, delta_mass_kg: -5}]
  aerodynamics:
    reference_diameter_m: 1.0
    reference_cg_m: [0.5, 0, 0]
    table_2d: ../../tests/fuzz/tables/aero2d.csv
parachutes:
  - name: chute
    nominal_diameter_m: 5
    drag_coefficient: 0.7
    porosity: 0.1
    inflated_radius_m: 1.7
    inflated_height_m: 1
    mass_kg: 5
    stages: [{fraction: 0.3, fill_time_s: 1}, {fraction: 0.7}]
    suspension: {unstretched_length_m: 10, riser_stiffness_N_m: 1e5, bridle_stiffness_N_m: 2e5,
                 bridle_count: 2, damping_N_s_m: 100, attachment_m: [1, 0, 0]}
    sm2: {aero_table: ../aero/main_slotted.csv, bridle_length_offsets_m: [0.1, -0.1]}
events:
  - {name: open, at: {altitude_m: 2500}, actions: [{snatch: chute}]}
  - {name: full, at: {after: open, delay_s: 3}, actions: [{disreef: chute}]}
  - {name: cut, at: {time_s: 60}, actions: [{bridle_cut: {parachute: chute, count: 1}}, {release: chute}]}
initial_state:
  altitude_m: 3000
  airspeed_m_s: 40
  flight_path_angle_deg: -60
  angle_of_attack_deg: 10
integrator: {output_interval_s: 0.05, max_time_s: 300, ground_altitude_m: 100}
sm2:
  turbulence: {seed: 3, wind_at_20ft_m_s: 5, exceedance: moderate}
