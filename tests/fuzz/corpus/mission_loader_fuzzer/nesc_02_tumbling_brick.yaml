# NASA/TM-2015-218675 ("Check-cases for verification of 6-Degree-of-Freedom flight vehicle
# simulations"), atmospheric check case 2: a brick (8 x 4 x 2 in, 5 lb) dropped from rest at
# 30 000 ft over the equator, tumbling at (p, q, r) = (10, 20, 30) deg/s, without any
# aerodynamic force or moment (the damping of case 3 set to zero);
# rotating WGS-84 Earth with J2 gravity, US 1976 atmosphere.
# Vehicle data converted from the TM's feet and slugs (1 slug = 14.5939029 kg, 1 ft = 0.3048 m,
# 1 slug ft^2 = 1.35581795 kg m^2). Reference values: tests/validation/; docs/validation.md.
name: nesc_02_tumbling_brick
environment:
  atmosphere: {model: us1976}
  earth: {model: wgs84, rotating: true, j2: true}
vehicle:
  name: NESC brick
  mass:
    mass_kg: 2.26796190          # 0.155404754 slug
    # 0.001894220, 0.006211019, 0.007194665 slug ft^2
    inertia_kg_m2: {Ixx: 0.00256821747, Iyy: 0.00842101104, Izz: 0.00975465594}
    cg_m: [0, 0, 0]
  aerodynamics:
    reference_diameter_m: 0.2032   # unused: S, b and c are given
    reference_area_m2: 0.0206449135  # 0.22222 ft^2
    span_m: 0.1016                 # b = 1/3 ft
    chord_m: 0.2032                # c = 2/3 ft
    rate_normalisation: half_length
    reference_cg_m: [0, 0, 0]
    coefficients: {Clp: 0, CMq: 0, Cnr: 0}
initial_state:
  latitude_deg: 0
  longitude_deg: 0
  altitude_m: 9144
  airspeed_m_s: 0
  flight_path_angle_deg: -90
  attitude_deg: {roll: 0, pitch: 0, yaw: 0}
  body_rates_rad_s: [0.174532925199, 0.349065850399, 0.523598775598]  # 10, 20, 30 deg/s
integrator:
  relative_tolerance: 1.0e-10
  absolute_tolerance: 1.0e-10
  output_interval_s: 0.1
  max_time_s: 30
  ground_altitude_m: 0
