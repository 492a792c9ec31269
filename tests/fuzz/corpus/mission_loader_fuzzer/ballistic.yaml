# Ballistic check case: a sphere-like body with constant coefficients, no parachutes, no events.
# Used by tests as a reference problem (vertical fall towards the terminal speed
# V_t = sqrt(2 m g / (rho S CX)), about 64 m/s at sea level for these values).
# Format: docs/mission-format.md.
name: ballistic
environment:
  atmosphere: {model: us1976}
  gravity: {model: constant, g0_m_s2: 9.80665}
vehicle:
  name: check sphere
  mass:
    mass_kg: 100
    # Solid sphere of radius 0.5 m: I = 2/5 m r^2 about every axis.
    inertia_kg_m2: {Ixx: 10, Iyy: 10, Izz: 10}
    cg_m: [0.5, 0, 0]
  aerodynamics:
    reference_diameter_m: 1.0
    reference_cg_m: [0.5, 0, 0]
    # Axial force only, the same at every angle: drag along +x, which opposes the airflow when
    # the body falls heat shield first (alpha = 180 deg). No moments, no damping.
    coefficients: {CX: 0.5}
initial_state:
  altitude_m: 3000
  airspeed_m_s: 50
  flight_path_angle_deg: -90
  heading_deg: 0
  # Body x axis pointing up (theta = gamma + alpha = -90 + 180 deg): heat shield down.
  attitude_deg: {roll: 0, pitch: 90, yaw: 0}
  body_rates_rad_s: [0, 0, 0]
integrator:
  relative_tolerance: 1.0e-7
  absolute_tolerance: 1.0e-7
  output_interval_s: 0.01
  max_time_s: 600
  ground_altitude_m: 0
