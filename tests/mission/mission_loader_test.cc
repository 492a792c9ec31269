// Tests of server/mission/mission_loader.cc: a complete mission maps onto the Mission struct, the
// shipped check mission loads, and every kind of bad input gives one InputError naming the origin,
// the line, the field path and what was found / allowed. Bad inputs are small edits of kBase.
#include "mission/mission_loader.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/text_file.h"
#include "mission/mission_parameters.h"

namespace parasim::mission {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
const char* const kOrigin = "test.yaml";

// A valid mission using every feature that needs no table file.
const std::string kBase = R"(name: test mission
environment:
  atmosphere: {model: us1976}
  gravity: {model: constant, g0_m_s2: 9.80665}
  wind:
    - {altitude_m: 0, north_m_s: 0, east_m_s: 5}
    - {altitude_m: 10000, north_m_s: 2, east_m_s: 10}
vehicle:
  name: capsule
  mass:
    mass_kg: 2716
    inertia_kg_m2: {Ixx: 1970, Iyy: 1750, Izz: 1570, Ixy: 10, Ixz: -20, Iyz: 5}
    cg_m: [0.812, 0, 0.112]
  aerodynamics:
    reference_diameter_m: 2.8
    reference_cg_m: [0.812, 0, 0]
    coefficients: {CX: 0.9, CMq: -0.1}
parachutes:
  - name: drogue
    nominal_diameter_m: 5.8
    drag_area_m2: 14.5
    wake_efficiency: 0.72
    porosity: 0.2
    inflated_radius_m: 2.0
    inflated_height_m: 1.4
    mass_kg: 25
    stages:
      - {fraction: 0.3, fill_time_s: 1.0, exponent: 2}
      - {fraction: 0.7, exponent: 2.5}
    suspension:
      unstretched_length_m: 30
      riser_stiffness_N_m: 2.0e5
      bridle_stiffness_N_m: 5.0e5
      bridle_count: 3
      damping_ratio: 0.3
      attachment_m: [2.05, 0, 0]
  - name: main
    canopy_count: 3
    nominal_diameter_m: 22.9
    drag_coefficient: 0.6
    cluster_efficiency: 0.9
    porosity: 0.15
    inflated_radius_m: 8
    inflated_height_m: 5
    mass_kg: 90
    added_mass: {follows_inflation: true, keep_rate_term: false}
    deployment_velocity_deficit_m_s: 3
    stages:
      - {fraction: 0.1, fill_time_s: 2}
      - {fraction: 0.3}
      - {fraction: 0.6, exponent: 2.5}
    suspension:
      unstretched_length_m: 40
      riser_stiffness_N_m: 1.0e6
      bridle_stiffness_N_m: 6.0e5
      bridle_count: 3
      damping_N_s_m: 1500
      attachment_m: [2.05, 0.1, 0]
events:
  - name: mortar_fire
    at: {time_s: 0}
  - name: cover_separation
    at: {altitude_m: 13666}
    actions:
      - mass: {mass_kg: 2690}
  - name: drogue_snatch
    at: {time_s: 3.34}
    actions: [{snatch: drogue}]
  - name: drogue_disreef
    at: {after: drogue_snatch, delay_s: 6}
    actions: [{disreef: drogue}]
  - name: drogue_cut
    at: {altitude_m: 6461}
    actions:
      - bridle_cut: {parachute: drogue, count: 3}
      - snatch: main
  - name: main_disreef_1
    at: {after: drogue_cut, delay_s: 6}
    actions: [{disreef: main}]
  - name: main_disreef_2
    at: {after: main_disreef_1}
    actions:
      - disreef: main
      - mass: {inertia_kg_m2: {Ixx: 1900, Iyy: 1700, Izz: 1500}, cg_m: [0.8, 0, 0.1]}
  - name: main_bridle_cut
    at: {altitude_m: 5360}
    actions:
      - bridle_cut: {parachute: main}
initial_state:
  altitude_m: 13994
  north_m: 100
  east_m: -50
  airspeed_m_s: 170
  flight_path_angle_deg: -75
  heading_deg: 30
  attitude_deg: {roll: 1, pitch: 92, yaw: 3}
  body_rates_rad_s: [0.01, -0.02, 0.03]
integrator:
  relative_tolerance: 1.0e-6
  output_interval_s: 0.001
  max_step_s: 0.5
  restart_step_s: 1.0e-4
  ground_altitude_m: 10
)";

/// `text` with its single occurrence of `from` replaced by `to`.
std::string Replace(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "`" << from << "` must occur exactly once in the base mission";
    return text;
  }
  return text.substr(0, at) + to + text.substr(at + from.size());
}

/// 1-based line of the first occurrence of `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "`" << needle << "` not in the text";
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

Mission Load(const std::string& text, const std::string& base_dir = "") {
  return LoadMissionFromString(text, kOrigin, base_dir);
}

/// The InputError message for `text` ("" and a failure when it loads).
std::string ErrorOf(const std::string& text, const std::string& base_dir = "") {
  try {
    Load(text, base_dir);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded without error:\n" << text;
  return "";
}

/// The message starts "test.yaml:LINE: PATH: " and contains every fragment.
void ExpectError(const std::string& message, int line, const std::string& path,
                 std::initializer_list<std::string> fragments) {
  const std::string head = std::string(kOrigin) + (line > 0 ? ":" + std::to_string(line) : "") +
                           ": " + (path.empty() ? "" : path + ": ");
  EXPECT_EQ(message.rfind(head, 0), 0u) << "expected prefix `" << head << "` in:\n" << message;
  for (const std::string& fragment : fragments) {
    EXPECT_NE(message.find(fragment), std::string::npos) << "expected `" << fragment << "` in:\n"
                                                         << message;
  }
}

/// Edit kBase (replace `from` by `to`) and expect an error at the line of `to`'s first line.
void ExpectEditError(const std::string& from, const std::string& to, const std::string& path,
                     std::initializer_list<std::string> fragments) {
  SCOPED_TRACE("edit `" + from + "` -> `" + to + "`");
  const std::string text = Replace(kBase, from, to);
  ExpectError(ErrorOf(text), LineOf(text, to.substr(0, to.find('\n'))), path, fragments);
}

/// A scratch folder holding table files, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::path(::testing::TempDir()) /
            ("mission_loader_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  void Write(const std::string& relative, const std::string& text) const {
    fs::create_directories((path_ / relative).parent_path());
    std::ofstream(path_ / relative) << text;
  }

 private:
  fs::path path_;
};

const char* const kAeroCsv =
    "# synthetic test table\n"
    "alpha_deg,CX,CZ,CM,CMq\n"
    "90,0.1,-1.0,0.1,-0.05\n"
    "180,0.9,0,0,-0.1\n"
    "270,0.1,1.0,-0.1,-0.05\n";
const char* const kAtmosphereCsv =
    "altitude_m,density_kg_m3,speed_of_sound_m_s\n"
    "0,1.225,340.29\n"
    "10000,0.41351,299.53\n"
    "20000,0.08891,295.07\n";

// ---- Valid input ---------------------------------------------------------------------------

TEST(MissionLoader, CompleteMissionMapsOntoTheStruct) {
  TempDir dir;
  dir.Write("aero/capsule.csv", kAeroCsv);
  dir.Write("missions/atm/day.csv", kAtmosphereCsv);
  std::string text = Replace(kBase, "{model: us1976}", "{model: table, table: atm/day.csv}");
  text = Replace(text, "coefficients: {CX: 0.9, CMq: -0.1}", "table: ../aero/capsule.csv");
  text = Replace(text, "  aerodynamics:\n",
                 "  mass_ramps:\n"
                 "    - {start_altitude_m: 13000, end_altitude_m: 12000, delta_mass_kg: -4}\n"
                 "  aerodynamics:\n");
  const std::string base_dir = (dir.path() / "missions").string();
  const Mission m = Load(text, base_dir);

  EXPECT_EQ(m.name, "test mission");
  EXPECT_EQ(m.source_path, kOrigin);

  // Environment; table paths resolved against the mission's folder.
  EXPECT_EQ(m.environment.atmosphere_model, AtmosphereModel::kTable);
  EXPECT_EQ(m.environment.atmosphere_table_path, (dir.path() / "missions/atm/day.csv").string());
  ASSERT_NE(m.environment.atmosphere, nullptr);
  EXPECT_NEAR(m.environment.atmosphere->At(0).density_kg_m3, 1.225, 1e-9);
  EXPECT_EQ(m.environment.gravity_model, GravityModel::kConstant);
  EXPECT_DOUBLE_EQ(m.environment.gravity_m_s2, 9.80665);
  ASSERT_EQ(m.environment.wind.samples().size(), 2u);
  EXPECT_DOUBLE_EQ(m.environment.wind.samples()[1].altitude_m, 10000);
  EXPECT_DOUBLE_EQ(m.environment.wind.samples()[1].north_m_s, 2);
  EXPECT_DOUBLE_EQ(m.environment.wind.samples()[1].east_m_s, 10);

  // Vehicle; products of inertia enter the tensor with a minus sign.
  const Vehicle& v = m.vehicle;
  EXPECT_EQ(v.name, "capsule");
  EXPECT_DOUBLE_EQ(v.mass.mass_kg, 2716);
  Eigen::Matrix3d inertia;
  inertia << 1970, -10, 20, -10, 1750, -5, 20, -5, 1570;
  EXPECT_EQ(v.mass.inertia_kg_m2, inertia);
  EXPECT_EQ(v.mass.cg_B_m, Eigen::Vector3d(0.812, 0, 0.112));
  ASSERT_EQ(v.mass_ramps.size(), 1u);
  EXPECT_DOUBLE_EQ(v.mass_ramps[0].start_altitude_m, 13000);
  EXPECT_DOUBLE_EQ(v.mass_ramps[0].end_altitude_m, 12000);
  EXPECT_DOUBLE_EQ(v.mass_ramps[0].delta_mass_kg, -4);
  EXPECT_DOUBLE_EQ(v.aero.reference_diameter_m, 2.8);
  EXPECT_EQ(v.aero.reference_cg_B_m, Eigen::Vector3d(0.812, 0, 0));
  EXPECT_EQ(v.aero.table_path, (dir.path() / "aero/capsule.csv").string());
  ASSERT_EQ(v.aero.table.rows().size(), 3u);
  EXPECT_DOUBLE_EQ(v.aero.table.rows()[1].alpha_deg, 180);
  EXPECT_DOUBLE_EQ(v.aero.table.rows()[1].c.cx, 0.9);

  // Parachutes: given values, defaults, and drag_coefficient -> drag area of one canopy.
  ASSERT_EQ(m.parachutes.size(), 2u);
  const Parachute& drogue = m.parachutes[0];
  EXPECT_EQ(drogue.name, "drogue");
  EXPECT_EQ(drogue.canopy_count, 1);
  EXPECT_DOUBLE_EQ(drogue.drag_area_m2, 14.5);
  EXPECT_DOUBLE_EQ(drogue.cluster_efficiency, 1);
  EXPECT_DOUBLE_EQ(drogue.wake_efficiency, 0.72);
  EXPECT_DOUBLE_EQ(drogue.porosity, 0.2);
  EXPECT_DOUBLE_EQ(drogue.inflated_radius_m, 2.0);
  EXPECT_DOUBLE_EQ(drogue.inflated_height_m, 1.4);
  EXPECT_DOUBLE_EQ(drogue.mass_kg, 25);
  EXPECT_FALSE(drogue.added_mass_follows_inflation);
  EXPECT_TRUE(drogue.keep_added_mass_rate);
  EXPECT_DOUBLE_EQ(drogue.deployment_velocity_deficit_m_s, 0);
  ASSERT_EQ(drogue.stages.size(), 2u);
  EXPECT_DOUBLE_EQ(drogue.stages[0].fraction, 0.3);
  ASSERT_TRUE(drogue.stages[0].fill_time_s.has_value());
  EXPECT_DOUBLE_EQ(*drogue.stages[0].fill_time_s, 1.0);
  EXPECT_DOUBLE_EQ(drogue.stages[0].exponent, 2);
  EXPECT_FALSE(drogue.stages[1].fill_time_s.has_value());  // Knacke's rule
  EXPECT_DOUBLE_EQ(drogue.stages[1].exponent, 2.5);
  EXPECT_DOUBLE_EQ(drogue.suspension.unstretched_length_m, 30);
  EXPECT_DOUBLE_EQ(drogue.suspension.riser_stiffness_N_m, 2.0e5);
  EXPECT_DOUBLE_EQ(drogue.suspension.bridle_stiffness_N_m, 5.0e5);
  EXPECT_EQ(drogue.suspension.bridle_count, 3);
  EXPECT_EQ(drogue.suspension.damping_ratio, std::optional<double>(0.3));
  EXPECT_FALSE(drogue.suspension.damping_N_s_m.has_value());
  EXPECT_EQ(drogue.suspension.attachment_B_m, Eigen::Vector3d(2.05, 0, 0));

  const Parachute& main = m.parachutes[1];
  EXPECT_EQ(main.canopy_count, 3);
  EXPECT_NEAR(main.drag_area_m2, 0.6 * kPi * 22.9 * 22.9 / 4, 1e-9);
  EXPECT_DOUBLE_EQ(main.cluster_efficiency, 0.9);
  EXPECT_DOUBLE_EQ(main.wake_efficiency, 1);
  EXPECT_TRUE(main.added_mass_follows_inflation);
  EXPECT_FALSE(main.keep_added_mass_rate);
  EXPECT_DOUBLE_EQ(main.deployment_velocity_deficit_m_s, 3);
  ASSERT_EQ(main.stages.size(), 3u);
  EXPECT_DOUBLE_EQ(main.stages[1].exponent, 2);  // default
  EXPECT_FALSE(main.suspension.damping_ratio.has_value());
  EXPECT_EQ(main.suspension.damping_N_s_m, std::optional<double>(1500));

  // Events in file order with their triggers and actions.
  ASSERT_EQ(m.events.size(), 8u);
  EXPECT_EQ(m.events[0].name, "mortar_fire");
  EXPECT_EQ(m.events[0].trigger.kind, TriggerKind::kTime);
  EXPECT_DOUBLE_EQ(m.events[0].trigger.time_s, 0);
  EXPECT_TRUE(m.events[0].actions.empty());
  EXPECT_EQ(m.events[1].trigger.kind, TriggerKind::kAltitude);
  EXPECT_DOUBLE_EQ(m.events[1].trigger.altitude_m, 13666);
  ASSERT_EQ(m.events[1].actions.size(), 1u);
  EXPECT_EQ(m.events[1].actions[0].kind, ActionKind::kMassChange);
  EXPECT_EQ(m.events[1].actions[0].mass_change.mass_kg, std::optional<double>(2690));
  EXPECT_FALSE(m.events[1].actions[0].mass_change.inertia_kg_m2.has_value());
  EXPECT_FALSE(m.events[1].actions[0].mass_change.cg_B_m.has_value());
  EXPECT_EQ(m.events[2].actions[0].kind, ActionKind::kSnatch);
  EXPECT_EQ(m.events[2].actions[0].parachute, "drogue");
  EXPECT_EQ(m.events[3].trigger.kind, TriggerKind::kAfterEvent);
  EXPECT_EQ(m.events[3].trigger.after_event, "drogue_snatch");
  EXPECT_DOUBLE_EQ(m.events[3].trigger.delay_s, 6);
  EXPECT_EQ(m.events[3].actions[0].kind, ActionKind::kDisreef);
  ASSERT_EQ(m.events[4].actions.size(), 2u);
  EXPECT_EQ(m.events[4].actions[0].kind, ActionKind::kBridleCut);
  EXPECT_EQ(m.events[4].actions[0].parachute, "drogue");
  EXPECT_EQ(m.events[4].actions[0].count, 3);
  EXPECT_EQ(m.events[4].actions[1].kind, ActionKind::kSnatch);
  EXPECT_DOUBLE_EQ(m.events[6].trigger.delay_s, 0);  // default
  const MassChange& change = m.events[6].actions[1].mass_change;
  EXPECT_FALSE(change.mass_kg.has_value());
  ASSERT_TRUE(change.inertia_kg_m2.has_value());
  EXPECT_EQ(*change.inertia_kg_m2, Eigen::Vector3d(1900, 1700, 1500).asDiagonal().toDenseMatrix());
  EXPECT_EQ(change.cg_B_m, std::optional<Eigen::Vector3d>(Eigen::Vector3d(0.8, 0, 0.1)));
  EXPECT_EQ(m.events[7].actions[0].count, 1);  // default

  // Initial state and integrator (given values and defaults).
  EXPECT_FALSE(m.initial.trim);
  EXPECT_DOUBLE_EQ(m.initial.altitude_m, 13994);
  EXPECT_DOUBLE_EQ(m.initial.north_m, 100);
  EXPECT_DOUBLE_EQ(m.initial.east_m, -50);
  EXPECT_DOUBLE_EQ(m.initial.airspeed_m_s, 170);
  EXPECT_DOUBLE_EQ(m.initial.flight_path_angle_deg, -75);
  EXPECT_DOUBLE_EQ(m.initial.heading_deg, 30);
  EXPECT_EQ(m.initial.euler_deg, Eigen::Vector3d(1, 92, 3));  // (roll, pitch, yaw)
  EXPECT_EQ(m.initial.body_rates_rad_s, Eigen::Vector3d(0.01, -0.02, 0.03));
  EXPECT_DOUBLE_EQ(m.integrator.relative_tolerance, 1e-6);
  EXPECT_DOUBLE_EQ(m.integrator.absolute_tolerance, 1e-7);
  EXPECT_DOUBLE_EQ(m.integrator.output_interval_s, 0.001);
  EXPECT_DOUBLE_EQ(m.integrator.max_time_s, 3600);
  EXPECT_DOUBLE_EQ(m.integrator.max_step_s, 0.5);
  EXPECT_DOUBLE_EQ(m.integrator.restart_step_s, 1e-4);
  EXPECT_DOUBLE_EQ(m.integrator.ground_altitude_m, 10);
}

TEST(MissionLoader, ConstantCoefficientsAndDefaults) {
  const Mission m = Load(kBase);
  EXPECT_TRUE(m.vehicle.aero.table_path.empty());
  const physics::LongitudinalCoefficients c = m.vehicle.aero.table.Evaluate(kPi);
  EXPECT_DOUBLE_EQ(c.cx, 0.9);
  EXPECT_DOUBLE_EQ(c.cz, 0);
  EXPECT_DOUBLE_EQ(c.cmq, -0.1);
  EXPECT_EQ(m.environment.atmosphere_model, AtmosphereModel::kUsStandard1976);
  ASSERT_NE(m.environment.atmosphere, nullptr);
  EXPECT_TRUE(m.environment.atmosphere_table_path.empty());

  // Without an environment section: US 1976, constant standard gravity, calm.
  const std::string bare = Replace(
      kBase,
      kBase.substr(kBase.find("environment:"), kBase.find("vehicle:") - kBase.find("environment:")),
      "");
  const Mission d = Load(bare);
  ASSERT_NE(d.environment.atmosphere, nullptr);
  EXPECT_EQ(d.environment.atmosphere_model, AtmosphereModel::kUsStandard1976);
  EXPECT_EQ(d.environment.gravity_model, GravityModel::kConstant);
  EXPECT_DOUBLE_EQ(d.environment.gravity_m_s2, 9.80665);
  EXPECT_DOUBLE_EQ(d.environment.earth_radius_m, 6356766);
  EXPECT_TRUE(d.environment.wind.calm());

  const Mission g =
      Load(Replace(kBase, "{model: constant, g0_m_s2: 9.80665}",
                   "{model: inverse_square, g0_m_s2: 9.81, earth_radius_m: 6371000}"));
  EXPECT_EQ(g.environment.gravity_model, GravityModel::kInverseSquare);
  EXPECT_DOUBLE_EQ(g.environment.gravity_m_s2, 9.81);
  EXPECT_DOUBLE_EQ(g.environment.earth_radius_m, 6371000);
  const Mission cubic = Load(Replace(kBase, "{model: us1976}", "{model: cubic_fit}"));
  EXPECT_EQ(cubic.environment.atmosphere_model, AtmosphereModel::kCubicFit);
  ASSERT_NE(cubic.environment.atmosphere, nullptr);
}

TEST(MissionLoader, PerAxisAerodynamicsAndSphereDrag) {
  const Mission m = Load(Replace(
      kBase, "    coefficients: {CX: 0.9, CMq: -0.1}\n",
      "    reference_area_m2: 0.0206\n    span_m: 0.1016\n    chord_m: 0.2032\n"
      "    rate_normalisation: half_length\n"
      "    coefficients: {CD: 0.1, Clp: -1, CMq: -1, Cnr: -0.5, CYbeta: -0.2, Clbeta: -0.3, "
      "Cnbeta: 0.4}\n"));
  const Aerodynamics& a = m.vehicle.aero;
  EXPECT_DOUBLE_EQ(a.reference_area_m2, 0.0206);
  EXPECT_DOUBLE_EQ(a.span_m, 0.1016);
  EXPECT_DOUBLE_EQ(a.chord_m, 0.2032);
  EXPECT_TRUE(a.half_length_rates);
  EXPECT_DOUBLE_EQ(a.cd, 0.1);
  ASSERT_TRUE(a.cnr.has_value());
  EXPECT_DOUBLE_EQ(*a.cnr, -0.5);
  EXPECT_DOUBLE_EQ(a.cy_beta, -0.2);
  EXPECT_DOUBLE_EQ(a.cl_beta, -0.3);
  EXPECT_DOUBLE_EQ(a.cn_beta, 0.4);
  // Defaults: the paper's d / V, S = pi d^2 / 4, yaw damping by symmetry.
  const Mission d = Load(kBase);
  EXPECT_FALSE(d.vehicle.aero.half_length_rates);
  EXPECT_EQ(d.vehicle.aero.reference_area_m2, 0);
  EXPECT_FALSE(d.vehicle.aero.cnr.has_value());
  ExpectEditError("    coefficients: {CX: 0.9, CMq: -0.1}\n",
                  "    rate_normalisation: half\n    coefficients: {CX: 0.9}\n",
                  "vehicle.aerodynamics.rate_normalisation", {"`diameter`", "`half_length`"});
}

TEST(MissionLoader, AerodynamicScaleFactorsMultiplyTheCoefficients) {
  // `scale` multiplies each longitudinal coefficient of the table (here the constant one);
  // those it does not name stay as they are.
  const Mission m = Load(Replace(kBase, "    coefficients: {CX: 0.9, CMq: -0.1}\n",
                                 "    coefficients: {CX: 0.9, CMq: -0.1}\n"
                                 "    scale: {CX: 1.1, CMq: 2}\n"));
  ASSERT_EQ(m.vehicle.aero.table.rows().size(), 1u);
  EXPECT_DOUBLE_EQ(m.vehicle.aero.table.rows()[0].c.cx, 0.9 * 1.1);
  EXPECT_DOUBLE_EQ(m.vehicle.aero.table.rows()[0].c.cmq, -0.2);
  ExpectEditError("    coefficients: {CX: 0.9, CMq: -0.1}\n",
                  "    scale: {CY: 1.1}\n    coefficients: {CX: 0.9, CMq: -0.1}\n",
                  "vehicle.aerodynamics.scale.CY", {"unknown key", "CX"});
  ExpectEditError("    coefficients: {CX: 0.9, CMq: -0.1}\n",
                  "    scale: {CX: -1}\n    coefficients: {CX: 0.9, CMq: -0.1}\n",
                  "vehicle.aerodynamics.scale.CX", {">= 0"});
}

TEST(MissionLoader, RoundEarthTakesGeodeticStartAndRefusesFlatEarthKeys) {
  const std::string round =
      Replace(Replace(kBase, "  gravity: {model: constant, g0_m_s2: 9.80665}\n",
                      "  earth: {model: wgs84}\n"),
              "  north_m: 100\n  east_m: -50\n", "  latitude_deg: 43.6\n  longitude_deg: 1.4\n");
  const Mission m = Load(round);
  EXPECT_EQ(m.environment.earth.model, EarthModel::kWgs84);
  EXPECT_TRUE(m.environment.earth.rotating);
  EXPECT_TRUE(m.environment.earth.j2);
  EXPECT_DOUBLE_EQ(m.initial.latitude_deg, 43.6);
  EXPECT_DOUBLE_EQ(m.initial.longitude_deg, 1.4);
  const Mission sphere =
      Load(Replace(round, "{model: wgs84}", "{model: sphere, rotating: false, radius_m: 6371000}"));
  EXPECT_EQ(sphere.environment.earth.model, EarthModel::kSphere);
  EXPECT_FALSE(sphere.environment.earth.rotating);
  EXPECT_FALSE(sphere.environment.earth.j2);  // a sphere's default: point mass
  EXPECT_DOUBLE_EQ(sphere.environment.earth.radius_m, 6371000);
  EXPECT_EQ(Load(kBase).environment.earth.model, EarthModel::kFlat);  // the default

  const std::string with_north = Replace(round, "  latitude_deg: 43.6\n", "  north_m: 5\n");
  ExpectError(ErrorOf(with_north), LineOf(with_north, "north_m: 5"), "initial_state.north_m",
              {"not allowed over a round Earth"});
  const std::string with_gravity =
      Replace(round, "  earth: {model: wgs84}\n",
              "  earth: {model: wgs84}\n  gravity: {model: constant}\n");
  ExpectError(ErrorOf(with_gravity), LineOf(with_gravity, "gravity:"), "environment.gravity",
              {"not allowed with a round Earth"});
  const std::string flat_latitude = Replace(kBase, "  north_m: 100\n", "  latitude_deg: 10\n");
  ExpectError(ErrorOf(flat_latitude), LineOf(flat_latitude, "latitude_deg"),
              "initial_state.latitude_deg", {"not allowed over a flat Earth"});
  const std::string wgs_radius = Replace(round, "{model: wgs84}", "{model: wgs84, radius_m: 1}");
  ExpectError(ErrorOf(wgs_radius), LineOf(wgs_radius, "radius_m: 1"), "environment.earth.radius_m",
              {"not allowed with earth model 'wgs84'"});
}

TEST(MissionLoader, AngleOfAttackGivesPitchFromFlightPathAngle) {
  const Mission m = Load(
      Replace(kBase, "attitude_deg: {roll: 1, pitch: 92, yaw: 3}", "angle_of_attack_deg: 167"));
  // euler = (roll 0, pitch gamma + alpha, yaw heading) = (0, -75 + 167, 30).
  EXPECT_EQ(m.initial.euler_deg, Eigen::Vector3d(0, 92, 30));
}

TEST(MissionLoader, TrimmedInitialState) {
  std::string text =
      Replace(kBase, "  airspeed_m_s: 170\n", "  trim: true\n  fix_flight_path: true\n");
  text = Replace(text, "  attitude_deg: {roll: 1, pitch: 92, yaw: 3}\n", "");
  const Mission m = Load(text);
  EXPECT_TRUE(m.initial.trim);
  EXPECT_TRUE(m.initial.trim_fix_flight_path);
  EXPECT_DOUBLE_EQ(m.initial.flight_path_angle_deg, -75);
  EXPECT_DOUBLE_EQ(m.initial.airspeed_m_s, 0);  // no guess

  // Trim computes the attitude: giving one is an error.
  const std::string with_attitude = Replace(kBase, "  airspeed_m_s: 170\n", "  trim: true\n");
  ExpectError(ErrorOf(with_attitude), LineOf(with_attitude, "attitude_deg"),
              "initial_state.attitude_deg", {"not allowed with trim: true"});
}

TEST(MissionLoader, BallisticCheckMissionLoads) {
  const std::string path = std::string(PARASIM_SOURCE_DIR) + "/config/missions/ballistic.yaml";
  const Mission m = LoadMission(path);
  EXPECT_EQ(m.name, "ballistic");
  EXPECT_EQ(m.source_path, path);
  EXPECT_TRUE(m.parachutes.empty());
  EXPECT_TRUE(m.events.empty());
  EXPECT_TRUE(m.vehicle.aero.table_path.empty());
  EXPECT_DOUBLE_EQ(m.vehicle.aero.table.Evaluate(kPi).cx, 0.5);
  EXPECT_DOUBLE_EQ(m.vehicle.aero.table.Evaluate(0.3).cm, 0);
  EXPECT_DOUBLE_EQ(m.initial.altitude_m, 3000);
  EXPECT_DOUBLE_EQ(m.initial.flight_path_angle_deg, -90);
  EXPECT_GT(m.initial.airspeed_m_s, 0);
  ASSERT_NE(m.environment.atmosphere, nullptr);
}

TEST(MissionLoader, NoEventsIsAllowed) {
  const std::size_t from = kBase.find("events:");
  const std::size_t to = kBase.find("initial_state:");
  const Mission none = Load(kBase.substr(0, from) + kBase.substr(to));
  EXPECT_TRUE(none.events.empty());
  const Mission empty = Load(kBase.substr(0, from) + "events: []\n" + kBase.substr(to));
  EXPECT_TRUE(empty.events.empty());
}

TEST(MissionLoader, MissingFileNamesIt) {
  try {
    LoadMission("/nonexistent/folder/mission.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/mission.yaml"), std::string::npos);
  }
}

// ---- One test per kind of bad input ----------------------------------------------------------

TEST(MissionLoaderError, YamlSyntax) {
  const std::string text = Replace(kBase, "  name: capsule\n", "  name: capsule\n   oops: 1\n");
  ExpectError(ErrorOf(text), LineOf(text, "oops"), "", {"YAML syntax error"});
  ExpectError(ErrorOf(""), 0, "", {"empty"});
  const std::string two = kBase + "---\nname: second\n";
  ExpectError(ErrorOf(two), LineOf(two, "name: second"), "", {"one YAML document, found 2"});
  const std::string three = kBase + "---\n---\nname: third\n";
  ExpectError(ErrorOf(three), LineOf(three, "name: third") - 1, "", {"one YAML document, found 3"});
}

// yaml-cpp 0.7 loads a document that starts with "," for ever, allocating as it goes (the
// fuzzer's mission_loader_fuzzer found it; tests/fuzz/corpus/mission_loader_fuzzer/regression-*).
TEST(MissionLoaderError, ATokenNoValueStartsWithIsASyntaxErrorNotAHang) {
  ExpectError(ErrorOf(","), 1, "", {"YAML syntax error: unexpected `,`", "(column 1)"});
  const std::string text = "# a comment\n, name: x\n";
  ExpectError(ErrorOf(text), 2, "", {"YAML syntax error: unexpected `,`"});
  const std::string second = kBase + "---\n,\n";
  ExpectError(ErrorOf(second), LineOf(second, "---") + 1, "",
              {"YAML syntax error: unexpected `,`"});
}

TEST(MissionLoaderError, UnknownKeyListsAllowedAndSuggestsClosest) {
  ExpectEditError("    mass_kg: 2716", "    mas_kg: 2716", "vehicle.mass.mas_kg",
                  {"unknown key `mas_kg`", "did you mean `mass_kg`?",
                   "`mass_kg`, `inertia_kg_m2`, "
                   "`cg_m`"});
  // Far from every allowed key: no suggestion.
  const std::string text =
      Replace(kBase, "name: test mission\n", "name: test mission\ncolour: 1\n");
  const std::string message = ErrorOf(text);
  ExpectError(message, 2, "colour", {"unknown key `colour`", "`initial_state`", "`integrator`"});
  EXPECT_EQ(message.find("did you mean"), std::string::npos) << message;
}

TEST(MissionLoaderError, MissingRequiredField) {
  // Reported at the parent map (the parachute item starts at its `name` line).
  const std::string text = Replace(kBase, "    porosity: 0.2\n", "");
  ExpectError(ErrorOf(text), LineOf(text, "- name: drogue"), "parachutes[0].porosity",
              {"missing required field `porosity`"});
}

TEST(MissionLoaderError, WrongType) {
  struct Case {
    std::string from, to, path, expected;
  };
  const Case cases[] = {
      {"mass_kg: 2716", "mass_kg: heavy", "vehicle.mass.mass_kg", "expected a number, got `heavy`"},
      {"mass_kg: 2716", "mass_kg: \"2716\"", "vehicle.mass.mass_kg",
       "expected a number, got the quoted string \"2716\""},
      {"bridle_count: 3\n      damping_ratio", "bridle_count: 2.5\n      damping_ratio",
       "parachutes[0].suspension.bridle_count", "expected an integer, got `2.5`"},
      {"name: test mission", "name: [test]", "name", "expected a string, got a list"},
      {"    stages:\n      - {fraction: 0.3, fill_time_s: 1.0, exponent: 2}\n"
       "      - {fraction: 0.7, exponent: 2.5}\n",
       "    stages: {fraction: 1}\n", "parachutes[0].stages", "expected a list, got a map"},
      {"  mass:\n    mass_kg: 2716\n"
       "    inertia_kg_m2: {Ixx: 1970, Iyy: 1750, Izz: 1570, Ixy: 10, Ixz: -20, Iyz: 5}\n"
       "    cg_m: [0.812, 0, 0.112]\n",
       "  mass: 5\n", "vehicle.mass", "expected a map, got `5`"},
      {"follows_inflation: true", "follows_inflation: maybe",
       "parachutes[1].added_mass.follows_inflation",
       "expected a bool (true or false), got `maybe`"},
      {"cg_m: [0.812, 0, 0.112]", "cg_m: [0.812, 0]", "vehicle.mass.cg_m",
       "expected a list of 3 numbers [x, y, z], got a list of 2"},
      {"reference_diameter_m: 2.8", "reference_diameter_m:",
       "vehicle.aerodynamics."
       "reference_diameter_m",
       "expected a number, got an empty value"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string text = Replace(kBase, c.from, c.to);
    ExpectError(ErrorOf(text), LineOf(text, c.to.substr(0, c.to.find('\n'))), c.path, {c.expected});
  }
}

TEST(MissionLoader, RiserDirectionIsTrailingUnlessTheFlightPathIsAsked) {
  EXPECT_FALSE(Load(kBase).parachutes[0].suspension.riser_along_flight_path);
  const std::string along =
      Replace(kBase, "      attachment_m: [2.05, 0, 0]\n",
              "      attachment_m: [2.05, 0, 0]\n      direction: flight_path\n");
  EXPECT_TRUE(Load(along).parachutes[0].suspension.riser_along_flight_path);
}

TEST(MissionLoaderError, RiserDirectionNamesTheAllowedValues) {
  ExpectEditError("      attachment_m: [2.05, 0, 0]\n",
                  "      direction: sideways\n      attachment_m: [2.05, 0, 0]\n",
                  "parachutes[0].suspension.direction", {"sideways", "trailing", "flight_path"});
}

TEST(MissionLoaderError, NegativeMass) {
  ExpectEditError("mass_kg: 25\n", "mass_kg: -25\n", "parachutes[0].mass_kg",
                  {"must be > 0, got -25"});
}

TEST(MissionLoaderError, ZeroDiameter) {
  ExpectEditError("reference_diameter_m: 2.8", "reference_diameter_m: 0",
                  "vehicle.aerodynamics.reference_diameter_m", {"must be > 0, got 0"});
}

TEST(MissionLoaderError, FractionOutsideUnitInterval) {
  ExpectEditError("{fraction: 0.3, fill_time_s: 1.0", "{fraction: 1.3, fill_time_s: 1.0",
                  "parachutes[0].stages[0].fraction", {"must be in (0, 1], got 1.3"});
  ExpectEditError("{fraction: 0.1,", "{fraction: 0,", "parachutes[1].stages[0].fraction",
                  {"must be in (0, 1], got 0"});
}

TEST(MissionLoaderError, EfficiencyOutsideUnitInterval) {
  ExpectEditError("cluster_efficiency: 0.9", "cluster_efficiency: 1.2",
                  "parachutes[1].cluster_efficiency", {"must be in (0, 1], got 1.2"});
  ExpectEditError("wake_efficiency: 0.72", "wake_efficiency: 0", "parachutes[0].wake_efficiency",
                  {"must be in (0, 1], got 0"});
}

TEST(MissionLoaderError, PorosityOutsideRange) {
  ExpectEditError("porosity: 0.15", "porosity: 0.6", "parachutes[1].porosity",
                  {"must be in [0, 0.5], got 0.6"});
}

TEST(MissionLoaderError, InertiaNotPositiveDefinite) {
  // Every diagonal element positive, but the products make the tensor indefinite.
  ExpectEditError("Ixy: 10, Ixz: -20", "Ixy: 1900, Ixz: -20", "vehicle.mass.inertia_kg_m2",
                  {"must be positive definite", "smallest principal moment of -"});
}

TEST(MissionLoaderError, NonFiniteNumber) {
  ExpectEditError("inflated_radius_m: 8", "inflated_radius_m: .inf",
                  "parachutes[1].inflated_radius_m", {"must be a finite number, got .inf"});
  ExpectEditError("altitude_m: 13994", "altitude_m: .nan", "initial_state.altitude_m",
                  {"must be a finite number, got .nan"});
  ExpectEditError("max_step_s: 0.5", "max_step_s: 1e999", "integrator.max_step_s",
                  {"must be a finite number, got 1e999"});
}

TEST(MissionLoaderError, ExclusivePairBothGiven) {
  const std::string text = Replace(kBase, "    drag_area_m2: 14.5\n",
                                   "    drag_area_m2: 14.5\n    drag_coefficient: 0.55\n");
  ExpectError(ErrorOf(text), LineOf(text, "drag_coefficient: 0.55"),
              "parachutes[0].drag_coefficient",
              {"give exactly one of `drag_area_m2` and `drag_coefficient`",
               "found `drag_area_m2` and `drag_coefficient`"});
}

TEST(MissionLoaderError, ExclusivePairNeitherGiven) {
  const std::string text = Replace(kBase, "      damping_N_s_m: 1500\n", "");
  // The suspension map starts at its first key.
  ExpectError(ErrorOf(text), LineOf(text, "unstretched_length_m: 40"), "parachutes[1].suspension",
              {"give exactly one of `damping_ratio` and `damping_N_s_m`, found none"});
}

TEST(MissionLoaderError, FractionsDoNotSumToOne) {
  const std::string text = Replace(kBase, "{fraction: 0.7, exponent: 2.5}", "{fraction: 0.6}");
  ExpectError(ErrorOf(text), LineOf(text, "{fraction: 0.3"), "parachutes[0].stages",
              {"must sum to 1", "got 0.9 (0.3 + 0.6)"});
}

TEST(MissionLoaderError, WindAltitudesNotIncreasing) {
  ExpectEditError("{altitude_m: 10000, north_m_s: 2", "{altitude_m: 0, north_m_s: 2",
                  "environment.wind[1].altitude_m", {"must increase strictly, got 0 after 0"});
}

TEST(MissionLoaderError, UnknownAfterEvent) {
  ExpectEditError("{after: drogue_snatch, delay_s: 6}", "{after: drogue_snach, delay_s: 6}",
                  "events[3].at.after",
                  {"unknown event `drogue_snach`", "did you mean `drogue_snatch`?",
                   "known events: `mortar_fire`, `cover_separation`, `drogue_snatch`"});
}

TEST(MissionLoaderError, AfterChainWithCycle) {
  const std::string text =
      Replace(kBase, "{after: drogue_cut, delay_s: 6}", "{after: main_disreef_2, delay_s: 6}");
  ExpectError(ErrorOf(text), LineOf(text, "{after: main_disreef_2"), "events[5].at.after",
              {"loops: main_disreef_1 -> main_disreef_2 -> main_disreef_1"});
  // An event after itself is the shortest cycle.
  ExpectEditError("{after: main_disreef_1}", "{after: main_disreef_2}", "events[6].at.after",
                  {"loops: main_disreef_2 -> main_disreef_2"});
}

TEST(MissionLoaderError, DuplicateEventName) {
  const std::string text = Replace(kBase, "  - name: main_bridle_cut", "  - name: drogue_cut");
  ExpectError(ErrorOf(text), LineOf(text, "  - name: drogue_cut\n    at: {altitude_m: 5360}"),
              "events[7].name",
              {"duplicate event name `drogue_cut`",
               "also events[4], line " + std::to_string(LineOf(text, "  - name: drogue_cut"))});
}

TEST(MissionLoaderError, DuplicateParachuteName) {
  const std::string text = Replace(kBase, "  - name: main\n", "  - name: drogue\n");
  const int second = LineOf(text, "  - name: drogue\n    canopy_count");
  ExpectError(ErrorOf(text), second, "parachutes[1].name",
              {"duplicate parachute name `drogue`", "also parachutes[0]"});
}

TEST(MissionLoaderError, ActionNamesUnknownParachute) {
  ExpectEditError("[{snatch: drogue}]", "[{snatch: drouge}]", "events[2].actions[0].snatch",
                  {"unknown parachute `drouge`", "did you mean `drogue`?",
                   "known parachutes: `drogue`, `main`"});
  ExpectEditError("{parachute: main}", "{parachute: mains2}",
                  "events[7].actions[0].bridle_cut.parachute",
                  {"unknown parachute `mains2`", "known parachutes: `drogue`, `main`"});
}

TEST(MissionLoaderError, DisreefWithNoStageLeft) {
  // The drogue has two stages: one disreef is allowed, a second has nothing to start.
  const std::string text =
      Replace(kBase, "      - snatch: main\n", "      - snatch: main\n      - disreef: drogue\n");
  ExpectError(
      ErrorOf(text), LineOf(text, "      - disreef: drogue"), "events[4].actions[2].disreef",
      {"`drogue` has 2 reefing stage(s), so at most 1 disreef(s)", "this is disreef number 2"});
}

TEST(MissionLoaderError, BridleCutAboveBridleCount) {
  ExpectEditError("{parachute: drogue, count: 3}", "{parachute: drogue, count: 4}",
                  "events[4].actions[0].bridle_cut.count",
                  {"cuts 4 bridle(s) of `drogue`", "bridle_count 3"});
  // Counted over the whole timeline: 3 + 1 more on `drogue`.
  const std::string text = Replace(kBase, "{parachute: main}", "{parachute: drogue}");
  ExpectError(ErrorOf(text), LineOf(text, "{parachute: drogue}"),
              "events[7].actions[0].bridle_cut.parachute", {"cuts 4 bridle(s) of `drogue`"});
}

// ---- Further checks --------------------------------------------------------------------------

TEST(MissionLoaderError, ExclusiveChoicesAndContext) {
  ExpectEditError("at: {time_s: 3.34}", "at: {time_s: 3.34, altitude_m: 13000}",
                  "events[2].at.altitude_m",
                  {"give exactly one of `time_s`, `altitude_m` and `after`"});
  ExpectEditError("at: {time_s: 3.34}", "at: {time_s: 3.34, delay_s: 1}", "events[2].at.delay_s",
                  {"not allowed without `after`"});
  ExpectEditError("{model: us1976}", "{model: us1967}", "environment.atmosphere.model",
                  {"unknown value `us1967`", "did you mean `us1976`?",
                   "allowed: `us1976`, `cubic_fit`, `table`"});
  ExpectEditError("      - mass: {mass_kg: 2690}", "      - mass: {}", "events[1].actions[0].mass",
                  {"at least one of `mass_kg`, `inertia_kg_m2` and `cg_m`"});
  ExpectEditError("[{disreef: drogue}]", "[{disreef: drogue, release: drogue}]",
                  "events[3].actions[0].release", {"give exactly one of `mass`, `snatch`"});
  const std::string low = Replace(kBase, "ground_altitude_m: 10", "ground_altitude_m: 14000");
  ExpectError(ErrorOf(low), LineOf(low, "altitude_m: 13994"), "initial_state.altitude_m",
              {"must be above integrator.ground_altitude_m (14000 m), got 13994"});
  const std::string twice =
      Replace(kBase, "    mass_kg: 2716\n", "    mass_kg: 2716\n    mass_kg: 2700\n");
  ExpectError(ErrorOf(twice), LineOf(twice, "mass_kg: 2700"), "vehicle.mass.mass_kg",
              {"duplicate key `mass_kg` (first given at line " +
               std::to_string(LineOf(twice, "mass_kg: 2716")) + ")"});
}

TEST(MissionLoaderError, ParachuteActionNeedsASnatch) {
  const std::string text = Replace(kBase, "[{snatch: drogue}]", "[]");
  ExpectError(ErrorOf(text), LineOf(text, "[{disreef: drogue}]"), "events[3].actions[0].disreef",
              {"`drogue` is never snatched"});
  const std::string twice =
      Replace(kBase, "      - snatch: main\n", "      - snatch: main\n      - snatch: drogue\n");
  ExpectError(ErrorOf(twice), LineOf(twice, "- snatch: drogue"), "events[4].actions[2].snatch",
              {"`drogue` is snatched a second time"});
}

TEST(MissionLoaderError, TableFiles) {
  TempDir dir;
  // A missing table is reported at the mission line that names it.
  const std::string missing =
      Replace(kBase, "{model: us1976}", "{model: table, table: nowhere.csv}");
  ExpectError(ErrorOf(missing, dir.path().string()), LineOf(missing, "nowhere.csv"),
              "environment.atmosphere.table", {"`nowhere.csv` not found"});
  ExpectEditError("{model: us1976}", "{model: table}", "environment.atmosphere.table",
                  {"missing required field `table`"});
  // A malformed table: table_io's own error (its file and line) comes through unchanged.
  dir.Write("bad.csv", "alpha_deg,CX,CZ,CM\n90,0.1,oops,0\n");
  try {
    Load(Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: bad.csv"),
         dir.path().string());
    ADD_FAILURE() << "no error for a malformed table";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2"), std::string::npos) << e.what();
  }
}

// ---- Files that are not text, not regular or too large (issue 12) ---------------------------

/// The InputError message of LoadMission(path) ("" and a failure when it loads).
std::string FileErrorOf(const std::string& path) {
  try {
    LoadMission(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded without error: " << path;
  return "";
}

void ExpectContains(const std::string& message, std::initializer_list<std::string> fragments) {
  for (const std::string& fragment : fragments) {
    EXPECT_NE(message.find(fragment), std::string::npos) << "expected `" << fragment << "` in:\n"
                                                         << message;
  }
}

TEST(MissionLoaderError, MissionThatIsNotARegularFileIsNotRead) {
  // Each would block or never end if read: refused from its type, at once.
  ExpectContains(FileErrorOf("/dev/zero"),
                 {"/dev/zero: ", "is a character device", "must be a regular file"});
  TempDir dir;
  ExpectContains(FileErrorOf(dir.path().string()),
                 {dir.path().string() + ": ", "is a folder", "must be a regular file"});
  const std::string fifo = (dir.path() / "mission.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);  // no writer: an open for reading would wait
  ExpectContains(FileErrorOf(fifo), {fifo + ": ", "is a FIFO", "must be a regular file"});
}

TEST(MissionLoaderError, MissionLargerThanTheLimit) {
  TempDir dir;
  const fs::path path = dir.path() / "huge.yaml";
  std::ofstream(path) << kBase;
  fs::resize_file(path, kMaxMissionFileBytes + 1);  // sparse: no 16 MiB written
  ExpectContains(FileErrorOf(path.string()),
                 {path.string() + ": ", std::to_string(kMaxMissionFileBytes + 1) + " bytes",
                  "at most 16 MiB"});
}

TEST(MissionLoaderError, TabInIndentationNamesTheLine) {
  const std::string text = Replace(kBase, "    mass_kg: 2716", "\tmass_kg: 2716");
  ExpectError(ErrorOf(text), LineOf(text, "\tmass_kg"), "",
              {"a tab character in the indentation (column 1)", "YAML indents with spaces only"});
  // A tab inside a value's text is allowed YAML; a tab where yaml-cpp trips gets a hint.
  const std::string in_flow = Replace(kBase, "{CX: 0.9, CMq: -0.1}", "{CX:\t0.9, CMq: -0.1}");
  EXPECT_NO_THROW(Load(in_flow));
}

TEST(MissionLoaderError, NulByteNamesTheLineAndColumn) {
  std::string text = Replace(kBase, "  name: capsule\n", "  name: caps");
  text = Replace(text, "  name: caps", std::string("  name: caps\0ule\n", 16));
  ExpectError(ErrorOf(text), LineOf(text, "  name: caps"), "",
              {"a NUL byte at column 13", "a mission file is YAML text"});
}

TEST(MissionLoaderError, ToleranceOutsideItsRange) {
  ExpectEditError("relative_tolerance: 1.0e-6", "relative_tolerance: 1",
                  "integrator.relative_tolerance", {"must be in [1e-14, 0.1], got 1"});
  const std::string atol = Replace(kBase, "relative_tolerance: 1.0e-6",
                                   "relative_tolerance: 1.0e-6\n  absolute_tolerance: 1e-17");
  ExpectError(ErrorOf(atol), LineOf(atol, "absolute_tolerance"), "integrator.absolute_tolerance",
              {"must be in [1e-14, 0.1], got 1e-17"});
  // The ends are allowed.
  EXPECT_NO_THROW(Load(Replace(kBase, "relative_tolerance: 1.0e-6", "relative_tolerance: 1e-14")));
  EXPECT_NO_THROW(Load(Replace(kBase, "relative_tolerance: 1.0e-6", "relative_tolerance: 0.1")));
}

TEST(MissionLoaderError, InertiaBreakingTheTriangleInequality) {
  // Principal moments 1750, 1570 and 3500 (no products): 1750 + 1570 < 3500.
  ExpectEditError("{Ixx: 1970, Iyy: 1750, Izz: 1570, Ixy: 10, Ixz: -20, Iyz: 5}",
                  "{Ixx: 3500, Iyy: 1750, Izz: 1570}", "vehicle.mass.inertia_kg_m2",
                  {"principal moments of inertia 1570, 1750 and 3500 kg m^2",
                   "break the triangle inequality", "at most the sum of the other two (3320"});
  // At a mass-change event too.
  ExpectEditError("{inertia_kg_m2: {Ixx: 1900, Iyy: 1700, Izz: 1500}",
                  "{inertia_kg_m2: {Ixx: 1, Iyy: 1, Izz: 5}",
                  "events[6].actions[1].mass.inertia_kg_m2", {"break the triangle inequality"});
  // A flat plate (equality) is a rigid body.
  EXPECT_NO_THROW(
      Load(Replace(kBase, "{Ixx: 1970, Iyy: 1750, Izz: 1570, Ixy: 10, Ixz: -20, Iyz: 5}",
                   "{Ixx: 1, Iyy: 2, Izz: 3}")));
}

TEST(MissionLoaderError, AltitudesOutsideTheAtmosphere) {
  ExpectEditError("altitude_m: 13994", "altitude_m: 90000", "initial_state.altitude_m",
                  {"must be inside the us1976 atmosphere's range [-5000, 86000] m, got 90000"});
  ExpectEditError("ground_altitude_m: 10", "ground_altitude_m: -6000",
                  "integrator.ground_altitude_m",
                  {"must be inside the us1976 atmosphere's range [-5000, 86000] m, got -6000"});
  const std::string cubic = Replace(Replace(kBase, "{model: us1976}", "{model: cubic_fit}"),
                                    "altitude_m: 13994", "altitude_m: 21000");
  ExpectError(ErrorOf(cubic), LineOf(cubic, "altitude_m: 21000"), "initial_state.altitude_m",
              {"must be inside the cubic_fit atmosphere's range [-5000, 20000] m, got 21000"});
  TempDir dir;
  dir.Write("day.csv", kAtmosphereCsv);  // 0 to 20 km
  const std::string text =
      Replace(Replace(kBase, "{model: us1976}", "{model: table, table: day.csv}"),
              "altitude_m: 13994", "altitude_m: 25000");
  ExpectError(ErrorOf(text, dir.path().string()), LineOf(text, "altitude_m: 25000"),
              "initial_state.altitude_m",
              {"must be inside the atmosphere table", "day.csv's range [0, 20000] m, got 25000"});
}

TEST(MissionLoaderError, TooManyOutputSamplesOrSteps) {
  // kBase: the default max_time_s, 3600 s.
  ExpectEditError("output_interval_s: 0.001", "output_interval_s: 1e-300",
                  "integrator.output_interval_s",
                  {"3600 / 1e-300 = 3.6e+303 output samples", "at most 100000000 are allowed"});
  ExpectEditError(
      "max_step_s: 0.5", "max_step_s: 1e-300", "integrator.max_step_s",
      {"must be 0 (no limit) or at least max_time_s / 100000000 = 3.6e-05 s", "got 1e-300"});
}

TEST(MissionLoaderError, RestartStepWithinTheSampleIntervalAndTheLargestStep) {
  // kBase: output_interval_s 0.001, max_step_s 0.5.
  ExpectEditError(
      "restart_step_s: 1.0e-4", "restart_step_s: 0.002", "integrator.restart_step_s",
      {"must be 0 (IDA's own estimate) or at most output_interval_s = 0.001 s", "got 0.002"});
  const std::string small_steps = Replace(kBase, "max_step_s: 0.5", "max_step_s: 5e-5");
  ExpectError(ErrorOf(small_steps), LineOf(small_steps, "restart_step_s"),
              "integrator.restart_step_s", {"at most max_step_s = 5e-05 s", "got 0.0001"});
  ExpectEditError("restart_step_s: 1.0e-4", "restart_step_s: -1e-4", "integrator.restart_step_s",
                  {"must be >= 0, got -1e-4"});
}

TEST(MissionLoader, TableLateralColumnsAndTwoDimensionalTable) {
  TempDir dir;
  // A 1-D table with lateral columns: held, and read as functions of alpha.
  dir.Write("lateral.csv",
            "alpha_deg,CX,CZ,CM,Cnr,CYbeta\n150,0.8,0.1,0.02,-0.1,-0.2\n210,0.8,-0.1,-0.02,-0.3,"
            "-0.4\n");
  const Mission m = Load(Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: lateral.csv"),
                         dir.path().string());
  EXPECT_TRUE(m.vehicle.aero.table.lateral_columns().cnr);
  EXPECT_TRUE(m.vehicle.aero.table.lateral_columns().cy_beta);
  EXPECT_FALSE(m.vehicle.aero.table.lateral_columns().cd);
  EXPECT_NEAR(m.vehicle.aero.table.EvaluateLateral(M_PI).cnr, -0.2, 1e-12);
  EXPECT_EQ(m.vehicle.aero.table_2d, nullptr);
  // A 2-D table under `table_2d`.
  dir.Write("grid.csv",
            "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn\n"
            "160,-10,1,0.1,0,0,0,0\n160,10,1,-0.1,0,0,0,0\n"
            "200,-10,1,0.1,0,0,0,0\n200,10,1,-0.1,0,0,0,0\n");
  const Mission g = Load(Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table_2d: grid.csv"),
                         dir.path().string());
  ASSERT_NE(g.vehicle.aero.table_2d, nullptr);
  EXPECT_EQ(g.vehicle.aero.table_2d->alpha_deg().size(), 2u);
  EXPECT_NE(g.vehicle.aero.table_path.find("grid.csv"), std::string::npos);
  // A malformed 2-D table: its file and line, then which field named it.
  dir.Write("ragged.csv",
            "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn\n"
            "160,-10,1,0,0,0,0,0\n160,10,1,0,0,0,0,0\n200,-10,1,0,0,0,0,0\n");
  const std::string ragged =
      Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table_2d: ragged.csv");
  ExpectContains(ErrorOf(ragged, dir.path().string()),
                 {"ragged.csv:4: beta_deg: non-rectangular grid",
                  "the table is vehicle.aerodynamics.table_2d at test.yaml:" +
                      std::to_string(LineOf(ragged, "table_2d: ragged.csv"))});
  // At most one of table, table_2d and coefficients.
  const std::string both = Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}",
                                   "coefficients: {CX: 0.9}\n    table_2d: grid.csv");
  const std::string message = ErrorOf(both, dir.path().string());
  EXPECT_NE(message.find("table_2d"), std::string::npos) << message;
  EXPECT_NE(message.find("coefficients"), std::string::npos) << message;
}

TEST(MissionLoaderError, TableWithOneRow) {
  TempDir dir;
  dir.Write("one.csv", "alpha_deg,CX,CZ,CM\n180,0.9,0,0\n");
  const std::string text = Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: one.csv");
  const std::string message = ErrorOf(text, dir.path().string());
  ExpectContains(message, {"one.csv:2: only one data row", "at least two rows",
                           "the table is vehicle.aerodynamics.table at test.yaml:" +
                               std::to_string(LineOf(text, "table: one.csv"))});
}

TEST(MissionLoaderError, TableThatIsAFolderOrADevice) {
  TempDir dir;
  fs::create_directories(dir.path() / "folder.csv");
  const std::string folder =
      Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: folder.csv");
  ExpectError(ErrorOf(folder, dir.path().string()), LineOf(folder, "folder.csv"),
              "vehicle.aerodynamics.table",
              {"`folder.csv` (" + (dir.path() / "folder.csv").string() + ") is a folder",
               "a table must be a regular CSV file"});
  const std::string device =
      Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: /dev/zero");
  ExpectError(ErrorOf(device), LineOf(device, "/dev/zero"), "vehicle.aerodynamics.table",
              {"`/dev/zero` is a character device", "a table must be a regular CSV file"});
}

TEST(MissionLoaderError, TableOutsideTheMissionFolder) {
  // Sharing tables in a sibling folder is allowed (the ARD mission does: ../aero/).
  TempDir dir;
  dir.Write("aero/capsule.csv", kAeroCsv);
  const std::string shared =
      Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: ../aero/capsule.csv");
  EXPECT_NO_THROW(Load(shared, (dir.path() / "missions").string()));
  // A file there that is not a table: the error says which field named it and that it lies
  // outside the mission's folder, and echoes at most 40 characters of the file.
  dir.Write("aero/notes.csv", std::string(300, 'x') + "\n1,2\n");
  const std::string wrong =
      Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: ../aero/notes.csv");
  const std::string message = ErrorOf(wrong, (dir.path() / "missions").string());
  ExpectContains(message, {"notes.csv:1: " + std::string(40, 'x') + "...: unknown column",
                           "the table is vehicle.aerodynamics.table at test.yaml:" +
                               std::to_string(LineOf(wrong, "notes.csv")),
                           "`../aero/notes.csv`, outside the mission's folder"});
  EXPECT_EQ(message.find(std::string(41, 'x')), std::string::npos) << message;
}

// ---- SM2 maps -------------------------------------------------------------------------------

const char* const kCanopyCsv =
    "# synthetic canopy table\n"
    "alpha_deg,CT,CN,CM,CMq\n"
    "0,0.55,0,0,-0.1\n"
    "90,0,0.3,-0.3,-0.1\n"
    "180,-0.27,0,0,-0.1\n";

/// kBase with `lines` (indented as keys of the drogue's entry) after the drogue's suspension.
std::string WithDrogueSm2(const std::string& lines, const std::string& text = kBase) {
  return Replace(text, "      attachment_m: [2.05, 0, 0]\n",
                 "      attachment_m: [2.05, 0, 0]\n" + lines);
}

TEST(MissionLoader, Sm2MapsParseIntoTheStruct) {
  TempDir dir;
  dir.Write("aero/canopy.csv", kCanopyCsv);
  std::string text = WithDrogueSm2(
      "    sm2:\n"
      "      aero_table: aero/canopy.csv\n"
      "      lines_length_m: 9\n"
      "      bridle_length_m: 2\n"
      "      bridle_attachments_m: [[1.85, 0, -0.35], [1.85, 0.303, 0.175], [1.85, -0.303, "
      "0.175]]\n"
      "      bridle_length_offsets_m: [0, 0.5, -1]\n"
      "      normal_added_mass_ratio: 0.4\n"
      "      rotational_added_inertia_m2: 2.5\n"
      "      inertia_kg_m2: {axial: 30, transverse: 20}\n"
      "      trim_offset_deg: -3\n");
  // The main's map is empty: every default.
  text = Replace(text, "      attachment_m: [2.05, 0.1, 0]\n",
                 "      attachment_m: [2.05, 0.1, 0]\n    sm2: {}\n");
  text +=
      "sm2:\n"
      "  turbulence: {seed: 7, wind_at_20ft_m_s: 15.4, exceedance: moderate,\n"
      "               high_altitude_sigma_m_s: 2, intensity_scale: 0.5, spacing_m: 0.5}\n";
  const Mission m = Load(text, dir.path().string());

  const Sm2Parachute& d = m.parachutes[0].sm2;
  EXPECT_TRUE(d.given);
  EXPECT_EQ(d.aero_table_path, (dir.path() / "aero/canopy.csv").string());
  ASSERT_EQ(d.aero.rows().size(), 3u);
  EXPECT_DOUBLE_EQ(d.aero.rows()[0].c.ct, 0.55);
  EXPECT_DOUBLE_EQ(d.aero.rows()[1].c.cm, -0.3);
  EXPECT_DOUBLE_EQ(d.lines_length_m, 9);
  EXPECT_DOUBLE_EQ(d.bridle_length_m, 2);
  ASSERT_EQ(d.bridle_attachments_B_m.size(), 3u);
  EXPECT_EQ(d.bridle_attachments_B_m[0], Eigen::Vector3d(1.85, 0, -0.35));
  EXPECT_EQ(d.bridle_attachments_B_m[1], Eigen::Vector3d(1.85, 0.303, 0.175));
  EXPECT_EQ(d.bridle_attachments_B_m[2], Eigen::Vector3d(1.85, -0.303, 0.175));
  EXPECT_EQ(d.bridle_length_offsets_m, (std::vector<double>{0, 0.5, -1}));  // -1 = -b/2: allowed
  EXPECT_EQ(d.normal_added_mass_ratio, std::optional<double>(0.4));
  EXPECT_EQ(d.rotational_added_inertia_m2, std::optional<double>(2.5));
  ASSERT_TRUE(d.inertia_kg_m2.has_value());
  EXPECT_EQ(*d.inertia_kg_m2, Eigen::Vector2d(30, 20));
  EXPECT_DOUBLE_EQ(d.trim_offset_deg, -3);

  // Defaults: lines 0.5 l_0, bridle 0.1 l_0 (l_0 = 40 m), every bridle at the riser attachment.
  const Sm2Parachute& mn = m.parachutes[1].sm2;
  EXPECT_TRUE(mn.given);
  EXPECT_TRUE(mn.aero_table_path.empty());
  EXPECT_DOUBLE_EQ(mn.lines_length_m, 20);
  EXPECT_DOUBLE_EQ(mn.bridle_length_m, 4);
  EXPECT_EQ(mn.bridle_attachments_B_m, (std::vector<Eigen::Vector3d>(3, {2.05, 0.1, 0})));
  EXPECT_EQ(mn.bridle_length_offsets_m, (std::vector<double>{0, 0, 0}));
  EXPECT_FALSE(mn.normal_added_mass_ratio.has_value());      // Lamb's spheroid
  EXPECT_FALSE(mn.rotational_added_inertia_m2.has_value());  // Lamb's spheroid
  EXPECT_FALSE(mn.inertia_kg_m2.has_value());                // hemispherical shell
  EXPECT_DOUBLE_EQ(mn.trim_offset_deg, 0);

  ASSERT_TRUE(m.sm2.turbulence.has_value());
  const physics::DrydenParameters& t = *m.sm2.turbulence;
  EXPECT_EQ(t.seed, 7u);
  EXPECT_DOUBLE_EQ(t.wind_at_20ft_m_s, 15.4);
  EXPECT_EQ(t.exceedance, physics::kModerateTurbulence);
  EXPECT_EQ(t.high_altitude_sigma_m_s, std::optional<double>(2));
  EXPECT_DOUBLE_EQ(t.intensity_scale, 0.5);
  EXPECT_DOUBLE_EQ(m.sm2.turbulence_spacing_m, 0.5);

  // No sm2 maps at all: nothing given, no turbulence. An empty turbulence map: every default.
  const Mission bare = Load(kBase);
  EXPECT_FALSE(bare.parachutes[0].sm2.given);
  EXPECT_FALSE(bare.sm2.turbulence.has_value());
  const Mission calm = Load(kBase + "sm2: {}\n");
  EXPECT_FALSE(calm.sm2.turbulence.has_value());
  const Mission light = Load(kBase + "sm2: {turbulence: {}}\n");
  ASSERT_TRUE(light.sm2.turbulence.has_value());
  EXPECT_EQ(light.sm2.turbulence->seed, 1u);
  EXPECT_EQ(light.sm2.turbulence->exceedance, physics::kLightTurbulence);
  EXPECT_DOUBLE_EQ(light.sm2.turbulence->wind_at_20ft_m_s, physics::kLightWindAt20Ft_m_s);
  EXPECT_FALSE(light.sm2.turbulence->high_altitude_sigma_m_s.has_value());
  EXPECT_DOUBLE_EQ(light.sm2.turbulence->intensity_scale, 1);
  EXPECT_DOUBLE_EQ(light.sm2.turbulence_spacing_m, 1.0);
}

TEST(MissionLoaderError, Sm2UnknownKey) {
  const std::string text = WithDrogueSm2("    sm2:\n      line_length_m: 9\n");
  ExpectError(ErrorOf(text), LineOf(text, "line_length_m: 9"), "parachutes[0].sm2.line_length_m",
              {"unknown key `line_length_m`", "did you mean `lines_length_m`?",
               "allowed keys here: `aero_table`, `lines_length_m`, `bridle_length_m`, "
               "`bridle_attachments_m`, `bridle_length_offsets_m`, `normal_added_mass_ratio`, "
               "`rotational_added_inertia_m2`, `inertia_kg_m2`, `trim_offset_deg`"});
  // The same at the top level's turbulence map.
  const std::string top = kBase + "sm2:\n  turbulence:\n    sead: 3\n";
  ExpectError(ErrorOf(top), LineOf(top, "sead: 3"), "sm2.turbulence.sead",
              {"unknown key `sead`", "did you mean `seed`?", "`exceedance`", "`spacing_m`"});
}

TEST(MissionLoaderError, Sm2AttachmentsNotOnePerBridle) {
  const std::string text = WithDrogueSm2(
      "    sm2:\n      bridle_attachments_m: [[1.85, 0, -0.35], [1.85, 0.303, 0.175]]\n");
  ExpectError(ErrorOf(text), LineOf(text, "bridle_attachments_m:"),
              "parachutes[0].sm2.bridle_attachments_m",
              {"needs one attachment point per bridle (suspension.bridle_count = 3), got 2"});
  // Each attachment is a position: three numbers.
  const std::string short_point = WithDrogueSm2(
      "    sm2:\n      bridle_attachments_m: [[1.85, 0, -0.35], [1.85, 0.3], [1.85, -0.3, 0.2]]\n");
  ExpectError(ErrorOf(short_point), LineOf(short_point, "bridle_attachments_m:"),
              "parachutes[0].sm2.bridle_attachments_m[1]",
              {"expected a list of 3 numbers [x, y, z], got a list of 2"});
  // And the offsets: one per bridle too.
  const std::string offsets = WithDrogueSm2("    sm2:\n      bridle_length_offsets_m: [0, 0]\n");
  ExpectError(ErrorOf(offsets), LineOf(offsets, "bridle_length_offsets_m:"),
              "parachutes[0].sm2.bridle_length_offsets_m",
              {"needs one offset per bridle (suspension.bridle_count = 3), got 2"});
}

TEST(MissionLoaderError, Sm2OffsetOutsideHalfTheBridleLength) {
  const std::string text = WithDrogueSm2(
      "    sm2:\n      bridle_length_m: 2\n      bridle_length_offsets_m: [0, 1.5, 0]\n");
  ExpectError(ErrorOf(text), LineOf(text, "bridle_length_offsets_m:"),
              "parachutes[0].sm2.bridle_length_offsets_m[1]", {"must be in [-1, 1], got 1.5"});
  // With the default bridle length 0.1 l_0 = 3 m the range is [-1.5, 1.5].
  const std::string by_default =
      WithDrogueSm2("    sm2:\n      bridle_length_offsets_m: [0, 0, -1.6]\n");
  ExpectError(ErrorOf(by_default), LineOf(by_default, "bridle_length_offsets_m:"),
              "parachutes[0].sm2.bridle_length_offsets_m[2]", {"must be in [-1.5, 1.5], got -1.6"});
}

TEST(MissionLoaderError, Sm2LinesAndBridleLeaveNoRiser) {
  // Reported at the sm2 map (its first key).
  const std::string text =
      WithDrogueSm2("    sm2:\n      lines_length_m: 25\n      bridle_length_m: 5\n");
  ExpectError(ErrorOf(text), LineOf(text, "lines_length_m: 25"), "parachutes[0].sm2",
              {"lines_length_m + bridle_length_m (25 + 5 m) must be shorter than "
               "suspension.unstretched_length_m (30 m)",
               "the riser takes the rest"});
  // After defaults: 27 m of lines and the default 3 m bridle fill l_0 = 30 m.
  const std::string by_default = WithDrogueSm2("    sm2: {lines_length_m: 27}\n");
  ExpectError(ErrorOf(by_default), LineOf(by_default, "sm2: {lines_length_m: 27}"),
              "parachutes[0].sm2", {"(27 + 3 m) must be shorter", "(30 m)"});
}

TEST(MissionLoaderError, Sm2AeroTableMissing) {
  TempDir dir;
  const std::string text = WithDrogueSm2("    sm2:\n      aero_table: nowhere.csv\n");
  ExpectError(ErrorOf(text, dir.path().string()), LineOf(text, "aero_table: nowhere.csv"),
              "parachutes[0].sm2.aero_table",
              {"file `nowhere.csv` not found", "relative to the mission file's folder"});
  // A table that is there but wrong: the table reader's message, naming the CSV and its line.
  dir.Write("bad_canopy.csv", "alpha_deg,CT,CN,CM\n0,0.5,0,0\n200,0.1,0,0\n");
  try {
    Load(WithDrogueSm2("    sm2:\n      aero_table: bad_canopy.csv\n"), dir.path().string());
    ADD_FAILURE() << "no error for a canopy table beyond 180 deg";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_canopy.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 180]"), std::string::npos) << e.what();
  }
}

TEST(MissionLoaderError, Sm2UnknownTurbulenceExceedance) {
  const std::string text = kBase + "sm2:\n  turbulence:\n    exceedance: heavy\n";
  ExpectError(ErrorOf(text), LineOf(text, "exceedance: heavy"), "sm2.turbulence.exceedance",
              {"unknown value `heavy`", "allowed: `light`, `moderate`, `severe`"});
  const std::string spacing = kBase + "sm2:\n  turbulence: {spacing_m: 0}\n";
  ExpectError(ErrorOf(spacing), LineOf(spacing, "turbulence: {spacing_m: 0}"),
              "sm2.turbulence.spacing_m", {"must be in [0.01, 100], got 0"});
}

TEST(MissionLoaderError, Sm2MoreThanEightBridles) {
  const std::string nine = Replace(kBase, "bridle_count: 3\n      damping_ratio",
                                   "bridle_count: 9\n      damping_ratio");
  const std::string text = WithDrogueSm2("    sm2:\n      lines_length_m: 9\n", nine);
  ExpectError(ErrorOf(text), LineOf(text, "lines_length_m: 9"), "parachutes[0].sm2",
              {"SM2 takes at most 8 bridles per parachute", "suspension.bridle_count is 9"});
  // Without an sm2 map the limit does not apply (SM1 has none).
  EXPECT_EQ(Load(nine).parachutes[0].suspension.bridle_count, 9);
}

TEST(MissionLoaderError, Sm2TrimOffsetOutsideRange) {
  const std::string text = WithDrogueSm2("    sm2: {trim_offset_deg: 50}\n");
  ExpectError(ErrorOf(text), LineOf(text, "sm2: {trim_offset_deg: 50}"),
              "parachutes[0].sm2.trim_offset_deg", {"must be in [-45, 45], got 50"});
}

// Whatever the input, the loader returns a mission or throws InputError: never anything else.
TEST(MissionLoaderRobustness, EveryTruncationAndLineEditGivesMissionOrInputError) {
  const auto load = [](const std::string& text) {
    try {
      Load(text);
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "unexpected " << e.what() << " for:\n" << text;
    }
  };
  for (std::size_t n = 0; n <= kBase.size(); n += 7) load(kBase.substr(0, n));
  const char* const values[] = {"~", "[]", "{}", "[1, 2, 3]", "-1", "0", ".nan", "\"x\"", "&a *a"};
  std::size_t start = 0;
  while (start < kBase.size()) {
    const std::size_t end = kBase.find('\n', start);
    const std::string before = kBase.substr(0, start), after = kBase.substr(end);
    const std::string line = kBase.substr(start, end - start);
    load(before + after.substr(1));  // line deleted
    const std::size_t colon = line.find(": ");
    if (colon != std::string::npos) {
      for (const char* value : values) load(before + line.substr(0, colon + 2) + value + after);
    }
    start = end + 1;
  }
}

// ---- Confinement to the server's folders (FileAccess, issue 13) -----------------------------

/// The InputError message for `text` loaded from `base_dir` with tables confined to `allowed`.
std::string ConfinedErrorOf(const std::string& text, const std::string& base_dir,
                            const std::vector<std::string>& allowed) {
  FileAccess access;
  access.allowed_folders = allowed;
  try {
    LoadMissionFromString(text, kOrigin, base_dir, access);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded without error";
  return "";
}

std::string WithTable(const std::string& path) {
  return Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table: " + path);
}

/// The message the loader must give for a refused path, written out independently.
std::string Refusal(const std::string& text, const std::string& path, const std::string& field,
                    const std::string& allowed) {
  return std::string(kOrigin) + ":" + std::to_string(LineOf(text, path)) + ": " + field +
         ": table path `" + path +
         "` is outside the folders this server reads missions from; allowed: files under " +
         allowed;
}

TEST(MissionLoaderConfined, TablesInsideTheAllowedFoldersLoad) {
  TempDir dir;
  dir.Write("missions/capsule.csv", kAeroCsv);
  dir.Write("aero/capsule.csv", kAeroCsv);
  const std::string missions = (dir.path() / "missions").string();
  const std::string aero = (dir.path() / "aero").string();
  FileAccess access;
  access.allowed_folders = {missions, aero};
  EXPECT_NO_THROW(LoadMissionFromString(WithTable("capsule.csv"), kOrigin, missions, access));
  // Up and back down into another allowed folder, as the ARD mission names ../aero/.
  EXPECT_NO_THROW(
      LoadMissionFromString(WithTable("../aero/capsule.csv"), kOrigin, missions, access));
  EXPECT_NO_THROW(
      LoadMissionFromString(WithTable(aero + "/capsule.csv"), kOrigin, missions, access));
  // A missing file inside keeps its detailed message.
  ExpectContains(ConfinedErrorOf(WithTable("nowhere.csv"), missions, {missions}),
                 {"`nowhere.csv` not found"});
}

TEST(MissionLoaderConfined, OutsidePathsGetOneMessageWhetherOrNotTheFileExists) {
  TempDir dir;
  dir.Write("missions/capsule.csv", kAeroCsv);
  dir.Write("secret/first_line_is_secret.csv", "alpha_deg,CX,CZ,CM\nSECRET-CONTENT\n");
  const std::string missions = (dir.path() / "missions").string();
  const std::vector<std::string> allowed = {missions};
  const std::string existing = dir.path().string() + "/secret/first_line_is_secret.csv";
  const std::string missing = dir.path().string() + "/secret/no_such_file.csv";
  const std::string with_existing = WithTable(existing);
  const std::string with_missing = WithTable(missing);
  const std::string a = ConfinedErrorOf(with_existing, missions, allowed);
  const std::string b = ConfinedErrorOf(with_missing, missions, allowed);
  EXPECT_EQ(a, Refusal(with_existing, existing, "vehicle.aerodynamics.table", missions));
  EXPECT_EQ(b, Refusal(with_missing, missing, "vehicle.aerodynamics.table", missions));
  // Byte for byte the same once the path itself is taken out.
  EXPECT_EQ(a.substr(a.find("` is outside")), b.substr(b.find("` is outside")));
  EXPECT_EQ(a.find("SECRET"), std::string::npos) << a;
  // A system file and a system path that does not exist: the same, and nothing of the file.
  const std::string passwd = ConfinedErrorOf(WithTable("/etc/passwd"), missions, allowed);
  const std::string nothing =
      ConfinedErrorOf(WithTable("/etc/no_such_file_here"), missions, allowed);
  EXPECT_EQ(passwd, Refusal(WithTable("/etc/passwd"), "/etc/passwd", "vehicle.aerodynamics.table",
                            missions));
  EXPECT_EQ(passwd.substr(passwd.find("` is outside")),
            nothing.substr(nothing.find("` is outside")));
  EXPECT_EQ(passwd.find("root:"), std::string::npos) << passwd;
  // Devices, folders and special files outside: the same message, nothing opened.
  for (const std::string path : {"/dev/zero", "/proc/self/environ", "/", "/etc"}) {
    const std::string text = WithTable(path);
    EXPECT_EQ(ConfinedErrorOf(text, missions, allowed),
              Refusal(text, path, "vehicle.aerodynamics.table", missions));
  }
}

TEST(MissionLoaderConfined, DotDotAndSymlinkEscapesAreRefused) {
  TempDir dir;
  dir.Write("secret/table.csv", kAeroCsv);
  dir.Write("missions/inside.csv", kAeroCsv);
  const std::string missions = (dir.path() / "missions").string();
  const std::vector<std::string> allowed = {missions};
  // `..` out of the folder, also through a folder inside that does not exist.
  for (const std::string path :
       {"../secret/table.csv", "../secret/missing.csv", "no_such_folder/../../secret/table.csv",
        "./../missions/../secret/table.csv"}) {
    const std::string text = WithTable(path);
    EXPECT_EQ(ConfinedErrorOf(text, missions, allowed),
              Refusal(text, path, "vehicle.aerodynamics.table", missions));
  }
  // A prefix of the folder's name is not the folder: missions_evil is not under missions.
  dir.Write("missions_evil/table.csv", kAeroCsv);
  const std::string sibling = WithTable("../missions_evil/table.csv");
  EXPECT_EQ(ConfinedErrorOf(sibling, missions, allowed),
            Refusal(sibling, "../missions_evil/table.csv", "vehicle.aerodynamics.table", missions));
  // A symbolic link inside that leads out: to a file, and to a folder.
  fs::create_symlink(dir.path() / "secret/table.csv", dir.path() / "missions/link.csv");
  fs::create_directory_symlink(dir.path() / "secret", dir.path() / "missions/linked_folder");
  for (const std::string path : {"link.csv", "linked_folder/table.csv"}) {
    const std::string text = WithTable(path);
    EXPECT_EQ(ConfinedErrorOf(text, missions, allowed),
              Refusal(text, path, "vehicle.aerodynamics.table", missions));
  }
  // A link that stays inside is fine; so is the folder reached through a link to it.
  fs::create_symlink(dir.path() / "missions/inside.csv", dir.path() / "missions/alias.csv");
  FileAccess access;
  access.allowed_folders = allowed;
  EXPECT_NO_THROW(LoadMissionFromString(WithTable("alias.csv"), kOrigin, missions, access));
  fs::create_directory_symlink(dir.path() / "missions", dir.path() / "missions_link");
  access.allowed_folders = {(dir.path() / "missions_link").string()};
  EXPECT_NO_THROW(LoadMissionFromString(WithTable("inside.csv"), kOrigin,
                                        (dir.path() / "missions_link").string(), access));
}

TEST(MissionLoaderConfined, EveryTableFieldIsConfined) {
  TempDir dir;
  const std::string missions = (dir.path() / "missions").string();
  fs::create_directories(missions);
  const std::vector<std::string> allowed = {missions};
  const std::string atmosphere =
      Replace(kBase, "{model: us1976}", "{model: table, table: /etc/passwd}");
  EXPECT_EQ(ConfinedErrorOf(atmosphere, missions, allowed),
            Refusal(atmosphere, "/etc/passwd", "environment.atmosphere.table", missions));
  const std::string grid =
      Replace(kBase, "coefficients: {CX: 0.9, CMq: -0.1}", "table_2d: /etc/passwd");
  EXPECT_EQ(ConfinedErrorOf(grid, missions, allowed),
            Refusal(grid, "/etc/passwd", "vehicle.aerodynamics.table_2d", missions));
  const std::string canopy = WithDrogueSm2("    sm2:\n      aero_table: /etc/passwd\n");
  EXPECT_EQ(ConfinedErrorOf(canopy, missions, allowed),
            Refusal(canopy, "/etc/passwd", "parachutes[0].sm2.aero_table", missions));
}

TEST(MissionLoaderConfined, WithoutConfinementAnyPathIsRead) {
  // `parasim run` reads a local user's own mission: its tables may be anywhere.
  TempDir dir;
  dir.Write("elsewhere/table.csv", kAeroCsv);
  const std::string path = (dir.path() / "elsewhere/table.csv").string();
  EXPECT_NO_THROW(Load(WithTable(path), (dir.path() / "missions").string()));
  ExpectContains(ErrorOf(WithTable("/etc/passwd")), {"/etc/passwd"});
}

// ---- Hardware in the loop: sensors and pyro channels (docs/hil.md) -----------------------------

const std::string kSensorsAndPyros = R"(sensors:
  - name: imu
    type: imu
    rate_hz: 400
    seed: 7
    position_m: [1.2, 0.0, 0.15]
    orientation_deg: [0, 0, 90]
    accelerometer:
      bias_m_s2: [0.02, -0.01, 0.015]
      scale_factor: [3.0e-4, 0, 0]
      noise_m_s2_per_rt_hz: 6.0e-4
      range_m_s2: 156.9
      resolution_m_s2: 4.8e-3
    gyroscope: {noise_rad_s_per_rt_hz: 8.7e-5, bias_walk_rad_s2_per_rt_hz: 1.0e-6}
  - name: baro
    type: barometer
    rate_hz: 50
    time_constant_s: 0.05
    noise_Pa: 2
  - name: gnss
    type: gnss
    rate_hz: 10
    latency_s: 0.1
    position_noise_m: [1.5, 1.5, 3]
pyros:
  - name: mortar
    delay_s: 3.34
    actions: [{snatch: drogue}]
  - name: cutters
    actions: [{disreef: main}, {bridle_cut: {parachute: drogue, count: 3}}]
)";

TEST(MissionLoaderTest, SensorsAndPyroChannelsMapOntoTheMission) {
  const Mission m = Load(kBase + kSensorsAndPyros);
  ASSERT_EQ(m.sensors.size(), 3u);
  const Sensor& imu = m.sensors[0];
  EXPECT_EQ(imu.name, "imu");
  EXPECT_EQ(imu.kind, SensorKind::kImu);
  EXPECT_EQ(imu.rate_hz, 400);
  EXPECT_EQ(imu.imu.rate_hz, 400);
  EXPECT_EQ(imu.imu.seed, 7u);
  EXPECT_EQ(imu.imu.position_B_m, Eigen::Vector3d(1.2, 0.0, 0.15));
  // Yawed 90 deg: the body's x axis is the sensor's -y, its y the sensor's x.
  EXPECT_NEAR((imu.imu.C_SB * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, -1, 0)).norm(), 0,
              1e-12);
  EXPECT_NEAR((imu.imu.C_SB * Eigen::Vector3d::UnitY() - Eigen::Vector3d(1, 0, 0)).norm(), 0,
              1e-12);
  EXPECT_EQ(imu.imu.accelerometer.bias, Eigen::Vector3d(0.02, -0.01, 0.015));
  EXPECT_EQ(imu.imu.accelerometer.scale_factor, Eigen::Vector3d(3.0e-4, 0, 0));
  EXPECT_EQ(imu.imu.accelerometer.noise_density, 6.0e-4);
  EXPECT_EQ(imu.imu.accelerometer.range, 156.9);
  EXPECT_EQ(imu.imu.accelerometer.resolution, 4.8e-3);
  EXPECT_EQ(imu.imu.gyroscope.noise_density, 8.7e-5);
  EXPECT_EQ(imu.imu.gyroscope.bias_random_walk, 1.0e-6);
  EXPECT_EQ(imu.imu.gyroscope.range, 0);  // not given: no saturation
  const Sensor& baro = m.sensors[1];
  EXPECT_EQ(baro.kind, SensorKind::kBarometer);
  EXPECT_EQ(baro.barometer.time_constant_s, 0.05);
  EXPECT_EQ(baro.barometer.noise_Pa, 2);
  EXPECT_EQ(baro.barometer.seed, sensors::SeedFromName("baro"));  // none given: from the name
  const Sensor& gnss = m.sensors[2];
  EXPECT_EQ(gnss.kind, SensorKind::kGnss);
  EXPECT_EQ(gnss.gnss.latency_s, 0.1);
  EXPECT_EQ(gnss.gnss.position_noise_m, Eigen::Vector3d(1.5, 1.5, 3));
  ASSERT_EQ(m.pyros.size(), 2u);
  EXPECT_EQ(m.pyros[0].name, "mortar");
  EXPECT_EQ(m.pyros[0].delay_s, 3.34);
  ASSERT_EQ(m.pyros[0].actions.size(), 1u);
  EXPECT_EQ(m.pyros[0].actions[0].kind, ActionKind::kSnatch);
  EXPECT_EQ(m.pyros[0].actions[0].parachute, "drogue");
  EXPECT_EQ(m.pyros[1].delay_s, 0);
  ASSERT_EQ(m.pyros[1].actions.size(), 2u);
  EXPECT_EQ(m.pyros[1].actions[1].kind, ActionKind::kBridleCut);
  EXPECT_EQ(m.pyros[1].actions[1].count, 3);
  // Without the lists: none.
  EXPECT_TRUE(Load(kBase).sensors.empty());
  EXPECT_TRUE(Load(kBase).pyros.empty());
}

TEST(MissionLoaderTest, BadSensorsAndPyroChannelsNameTheLineAndTheField) {
  // Edits of the sensors and pyros part only (kBase has lines of the same text).
  auto expect = [&](const std::string& from, const std::string& to, const std::string& path,
                    std::initializer_list<std::string> fragments) {
    SCOPED_TRACE("edit `" + from + "` -> `" + to + "`");
    const std::size_t at = kSensorsAndPyros.find(from);
    ASSERT_NE(at, std::string::npos);
    const std::string part =
        kSensorsAndPyros.substr(0, at) + to + kSensorsAndPyros.substr(at + from.size());
    const int line = static_cast<int>(std::count(kBase.begin(), kBase.end(), '\n') +
                                      std::count(part.begin(), part.begin() + at, '\n')) +
                     1;
    ExpectError(ErrorOf(kBase + part), line, path, fragments);
  };
  expect("type: imu", "type: lidar", "sensors[0].type", {"unknown value `lidar`", "`imu`"});
  expect("rate_hz: 400", "rate_hz: 2000", "sensors[0].rate_hz", {"in (0, 1000]", "2000"});
  expect("rate_hz: 50", "rate_hz: 0", "sensors[1].rate_hz", {"in (0, 1000]"});
  expect("time_constant_s: 0.05", "latency_s: 0.05", "sensors[1].latency_s",
         {"unknown key `latency_s`", "`time_constant_s`"});
  expect("noise_Pa: 2", "noise_Pa: -2", "sensors[1].noise_Pa", {">= 0"});
  expect("name: baro", "name: imu", "sensors[1].name", {"duplicate sensor name `imu`"});
  expect("name: gnss", "name: gnss/1", "sensors[2].name", {"invalid sensor name"});
  expect("scale_factor: [3.0e-4, 0, 0]", "scale_factor: [0.7, 0, 0]",
         "sensors[0].accelerometer.scale_factor", {"(-0.5, 0.5)"});
  expect("noise_m_s2_per_rt_hz: 6.0e-4", "noise_rad_s_per_rt_hz: 6.0e-4",
         "sensors[0].accelerometer.noise_rad_s_per_rt_hz", {"unknown key"});
  expect("delay_s: 3.34", "delay_s: -1", "pyros[0].delay_s", {"in [0, 600]"});
  expect("actions: [{snatch: drogue}]", "actions: [{snatch: drouge}]", "pyros[0].actions[0].snatch",
         {"unknown parachute `drouge`", "did you mean `drogue`"});
  expect("actions: [{snatch: drogue}]", "actions: [{mass: {mass_kg: 10}}]", "pyros[0].actions[0]",
         {"put a mass change in the timeline"});
  expect("actions: [{snatch: drogue}]", "actions: []", "pyros[0].actions", {"at least one action"});
  expect("name: cutters", "name: mortar", "pyros[1].name", {"duplicate pyro channel name"});
}

TEST(MissionLoaderTest, TheHilArdIsTheArdButForItsTimelineSensorsAndPyros) {
  const std::string dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  const std::string ard =
      ReadRegularTextFile(dir + "/ard.yaml", kMaxMissionFileBytes, "mission file");
  const std::string hil =
      ReadRegularTextFile(dir + "/ard_hil.yaml", kMaxMissionFileBytes, "mission file");
  // The vehicle and parachutes (from the line after `name:` to `events:`) and everything from
  // `sm2:` on, line for line: the calibrated ARD, flown by a flight computer.
  auto part = [](const std::string& text, const std::string& from, const std::string& to) {
    const std::size_t a = text.find(from);
    const std::size_t b = to.empty() ? text.size() : text.find(to, a);
    EXPECT_NE(a, std::string::npos) << from;
    EXPECT_NE(b, std::string::npos) << to;
    return text.substr(a, b - a);
  };
  EXPECT_EQ(part(ard, "\nenvironment:", "\nevents:"), part(hil, "\nenvironment:", "\nevents:"));
  EXPECT_EQ(part(ard, "\nsm2:\n", ""), part(hil, "\nsm2:\n", ""));
  const Mission m = LoadMission(dir + "/ard_hil.yaml");
  // No parachute action left in its timeline: every deployment is a pyro channel's.
  for (const Event& e : m.events) {
    for (const Action& a : e.actions) EXPECT_EQ(a.kind, ActionKind::kMassChange) << e.name;
  }
  EXPECT_EQ(m.sensors.size(), 3u);
  EXPECT_EQ(m.pyros.size(), 8u);
}

}  // namespace
// SM2's calibration: parameter names to values, kept in file order, each checked by the loader;
// the file's own (SM1's) values are left alone.
TEST(MissionLoader, Sm2CalibrationIsCheckedAndKeptInOrder) {
  const Mission m = Load(kBase +
                         "sm2:\n  calibration:\n    parachutes.drogue.drag_area_m2: 12.5\n"
                         "    initial_state.airspeed_m_s: 150\n");
  ASSERT_EQ(m.sm2.calibration.size(), 2u);
  EXPECT_EQ(m.sm2.calibration[0].first, "parachutes.drogue.drag_area_m2");
  EXPECT_DOUBLE_EQ(m.sm2.calibration[0].second, 12.5);
  EXPECT_EQ(m.sm2.calibration[1].first, "initial_state.airspeed_m_s");
  EXPECT_DOUBLE_EQ(m.sm2.calibration[1].second, 150);
  EXPECT_NE(m.parachutes[0].drag_area_m2, 12.5);
  const std::string bad = kBase + "sm2:\n  calibration:\n    parachutes.pilot.drag_area_m2: 3\n";
  ExpectError(ErrorOf(bad), LineOf(bad, "parachutes.pilot"),
              "sm2.calibration.parachutes.pilot.drag_area_m2",
              {"no parachute named 'pilot'", "allowed names: initial_state.airspeed_m_s"});
  const std::string negative =
      kBase + "sm2:\n  calibration:\n    parachutes.main.drag_area_m2: -1\n";
  ExpectError(ErrorOf(negative), LineOf(negative, "parachutes.main.drag_area_m2"),
              "sm2.calibration.parachutes.main.drag_area_m2", {"must stay > 0"});
}

// The fingerprint of a mission (Mission::fingerprint): its text and its tables, byte for byte,
// wherever they are; a parameter set afterwards makes it another mission.
TEST(MissionLoader, AMissionsFingerprintFollowsItsTextItsTablesAndItsParameters) {
  const std::string ard = std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml";
  const Mission original = LoadMission(ard);
  const std::string fingerprint = original.fingerprint;
  EXPECT_EQ(fingerprint.rfind("fnv1a64:", 0), 0u) << fingerprint;
  EXPECT_EQ(fingerprint.size(), 8u + 16u);
  EXPECT_EQ(LoadMission(ard).fingerprint, fingerprint);
  std::string text = ReadRegularTextFile(ard, kMaxMissionFileBytes, "mission");
  text.replace(text.find("name: ARD"), 9, "name: ARD2");
  EXPECT_NE(
      LoadMissionFromString(text, "ard2.yaml", std::string(PARASIM_SOURCE_DIR) + "/config/missions")
          .fingerprint,
      fingerprint);
  // The same bytes elsewhere are the same mission; a table's number changed is another.
  TempDir dir;
  fs::create_directories(dir.path() / "missions");
  fs::create_directories(dir.path() / "aero");
  fs::copy_file(ard, dir.path() / "missions" / "ard.yaml");
  for (const char* table : {"ard_capsule.csv", "drogue_conical_ribbon.csv", "main_slotted.csv"}) {
    fs::copy_file(fs::path(PARASIM_SOURCE_DIR) / "config" / "aero" / table,
                  dir.path() / "aero" / table);
  }
  const std::string copy = (dir.path() / "missions" / "ard.yaml").string();
  EXPECT_EQ(LoadMission(copy).fingerprint, fingerprint);
  const std::string capsule = (dir.path() / "aero" / "ard_capsule.csv").string();
  std::string table = ReadRegularTextFile(capsule, kMaxTableFileBytes, "table");
  const size_t row = table.find("270.0,0.315569");
  ASSERT_NE(row, std::string::npos);
  table.replace(row, 14, "270.0,0.315570");
  std::ofstream(capsule, std::ios::binary) << table;
  EXPECT_NE(LoadMission(copy).fingerprint, fingerprint);
  // A parameter changed in memory: another mission (the value exactly), the same value again
  // the same one.
  Mission changed = original, again = original;
  ASSERT_TRUE(SetParameter(&changed, "initial_state.airspeed_m_s", 170.0).ok());
  ASSERT_TRUE(SetParameter(&again, "initial_state.airspeed_m_s", 170.0).ok());
  EXPECT_NE(changed.fingerprint, fingerprint);
  EXPECT_EQ(changed.fingerprint, again.fingerprint);
  ASSERT_TRUE(SetParameter(&again, "initial_state.airspeed_m_s", 170.0000001).ok());
  EXPECT_NE(changed.fingerprint, again.fingerprint);
}

}  // namespace parasim::mission
