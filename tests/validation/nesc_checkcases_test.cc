// Verification against NASA/TM-2015-218675, "Check-cases for verification of 6-Degree-of-Freedom
// flight vehicle simulations" (atmospheric cases 1, 2, 3 and 6): each mission in
// config/validation/ runs for 30 s and its final state must lie within the spread of the
// published results of NASA's participating tools (data/nesc_atmos_t30.csv), widened by a small
// margin per kind of quantity (kMargins below; why each is what it is: docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mission/mission_loader.h"
#include "sim/simulation.h"

namespace parasim {
namespace {

constexpr double kFoot_m = 0.3048;  // exact, by definition

struct Reference {
  int check_case = 0;
  std::string quantity;
  std::string unit;
  std::vector<double> values;  ///< one per tool that published it
};

std::vector<Reference> LoadReferences() {
  const std::string path =
      std::string(PARASIM_SOURCE_DIR) + "/tests/validation/data/nesc_atmos_t30.csv";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<Reference> out;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::stringstream cells(line);
    std::string cell;
    Reference r;
    std::getline(cells, cell, ',');
    r.check_case = std::stoi(cell);
    std::getline(cells, r.quantity, ',');
    std::getline(cells, r.unit, ',');
    while (std::getline(cells, cell, ',')) {
      if (!cell.empty()) r.values.push_back(std::stod(cell));
    }
    out.push_back(r);
  }
  return out;
}

/// The reference in SI (lengths) or degrees (angles, rates: compared as published).
double InParasimUnits(double value, const std::string& unit) {
  if (unit == "ft" || unit == "ft_s") return value * kFoot_m;
  return value;  // deg, deg_s
}

double Quantity(const sim::Sample& s, const std::string& name) {
  const std::map<std::string, double> values = {
      {"altitude", s.altitude_m}, {"v_down", s.v_down_m_s}, {"v_east", s.v_east_m_s},
      {"yaw", s.yaw_deg},         {"pitch", s.pitch_deg},   {"roll", s.roll_deg},
      {"p", s.p_deg_s},           {"q", s.q_deg_s},         {"r", s.r_deg_s}};
  const auto it = values.find(name);
  EXPECT_NE(it, values.end()) << name;
  return it == values.end() ? NAN : it->second;
}

/// How far outside the tools' spread parasim may lie: a few times the rounding of the
/// published columns and the integrators' tolerance, far below any modelling error (a wrong
/// gravity model moves the altitude by metres, a missing Earth rate the roll by 0.125 deg).
double Margin(const std::string& quantity) {
  if (quantity == "altitude") return 0.02;                                  // m
  if (quantity == "v_down" || quantity == "v_east") return 0.002;           // m/s
  if (quantity == "p" || quantity == "q" || quantity == "r") return 0.002;  // deg/s
  return 0.02;                                                              // deg
}

const char* MissionFile(int check_case) {
  switch (check_case) {
    case 1:
      return "nesc_01_dropped_sphere.yaml";
    case 2:
      return "nesc_02_tumbling_brick.yaml";
    case 3:
      return "nesc_03_tumbling_brick_damping.yaml";
    default:
      return "nesc_06_sphere_with_drag.yaml";
  }
}

sim::Sample RunToEnd(int check_case) {
  const std::string path =
      std::string(PARASIM_SOURCE_DIR) + "/config/validation/" + MissionFile(check_case);
  auto mission = std::make_shared<const mission::Mission>(mission::LoadMission(path));
  sim::Simulation simulation(mission, {});
  sim::Sample last;
  const Status status = simulation.Run([&](const sim::Sample& s) { last = s; });
  EXPECT_TRUE(status.ok()) << status.ToString();
  return last;
}

class NescCheckCase : public ::testing::TestWithParam<int> {};

TEST_P(NescCheckCase, FinalStateLiesWithinTheSpreadOfNasaTools) {
  const int check_case = GetParam();
  const sim::Sample end = RunToEnd(check_case);
  ASSERT_NEAR(end.time_s, 30.0, 1e-9);
  EXPECT_TRUE(end.has_geodetic);
  int compared = 0;
  for (const Reference& r : LoadReferences()) {
    if (r.check_case != check_case) continue;
    ASSERT_GE(r.values.size(), 3u) << r.quantity;
    double lo = InParasimUnits(r.values[0], r.unit), hi = lo;
    for (double v : r.values) {
      lo = std::min(lo, InParasimUnits(v, r.unit));
      hi = std::max(hi, InParasimUnits(v, r.unit));
    }
    const double value = Quantity(end, r.quantity);
    const double margin = Margin(r.quantity);
    // Printed for docs/validation.md: parasim, the tools' range, and the distance outside it.
    const double outside = value < lo ? lo - value : value > hi ? value - hi : 0.0;
    std::printf("case %d %-8s parasim %.6f  tools [%.6f, %.6f]  outside %.6f\n", check_case,
                r.quantity.c_str(), value, lo, hi, outside);
    EXPECT_GE(value, lo - margin) << "case " << check_case << " " << r.quantity;
    EXPECT_LE(value, hi + margin) << "case " << check_case << " " << r.quantity;
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

INSTANTIATE_TEST_SUITE_P(AtmosphericCases, NescCheckCase, ::testing::Values(1, 2, 3, 6),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return "Case" + std::to_string(param_info.param);
                         });

}  // namespace
}  // namespace parasim
