# NASA/TM-2015-218675 ("Check-cases for verification of 6-Degree-of-Freedom flight vehicle
# simulations"), atmospheric check case 1: a sphere dropped from rest at 30 000 ft over the
# equator and the prime meridian, no aerodynamics, rotating WGS-84 Earth with J2 gravity.
# Vehicle data converted from the TM's feet and slugs (1 slug = 14.5939029 kg, 1 ft = 0.3048 m).
# Reference values and tolerances: tests/validation/; results: docs/validation.md.
name: nesc_01_dropped_sphere
environment:
  atmosphere: {model: us1976}
  earth: {model: wgs84, rotating: true, j2: true}
vehicle:
  name: NESC sphere
  mass:
    mass_kg: 14.5939029372      # 1 slug
    inertia_kg_m2: {Ixx: 4.88094461, Iyy: 4.88094461, Izz: 4.88094461}  # 3.6 slug ft^2
    cg_m: [0, 0, 0]
  aerodynamics:
    reference_diameter_m: 0.1524  # 0.5 ft: S = 0.1963495 ft^2
    reference_cg_m: [0, 0, 0]
    coefficients: {CD: 0}
initial_state:
  latitude_deg: 0
  longitude_deg: 0
  altitude_m: 9144              # 30 000 ft
  airspeed_m_s: 0
  flight_path_angle_deg: -90
  attitude_deg: {roll: 0, pitch: 0, yaw: 0}
  body_rates_rad_s: [0, 0, 0]
integrator:
  relative_tolerance: 1.0e-10
  absolute_tolerance: 1.0e-10
  output_interval_s: 0.1
  max_time_s: 30
  ground_altitude_m: 0
