// Tests of server/mission/table_io.cc: good files load, every kind of bad input is reported with
// file, line, column and what is allowed; the project's ARD capsule table has the published
// trim-point properties (ARD.md, "Payload aerodynamics").
#include "mission/table_io.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/error.h"

namespace parasim::mission {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Rad(double deg) { return deg * kPi / 180.0; }

/// A file in the temporary folder with a unique name, removed at the end of the test.
class TempFile {
 public:
  explicit TempFile(const std::string& contents) {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (std::filesystem::temp_directory_path() /
             ("parasim_table_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()) +
              "_" + std::to_string(counter++) + ".csv"))
                .string();
    std::ofstream(path_, std::ios::binary) << contents;
  }
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The InputError message thrown by load(path), or a failure if none is thrown.
template <typename Load>
std::string ErrorOf(Load load, const std::string& path) {
  try {
    load(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

std::string AeroError(const std::string& contents) {
  const TempFile file(contents);
  std::string message = ErrorOf(LoadAeroTableCsv, file.path());
  // Every message starts with the file's name.
  EXPECT_EQ(message.rfind(file.path(), 0), 0u) << message;
  return message;
}

std::string CanopyError(const std::string& contents) {
  const TempFile file(contents);
  std::string message = ErrorOf(LoadCanopyAeroTableCsv, file.path());
  EXPECT_EQ(message.rfind(file.path(), 0), 0u) << message;
  return message;
}

std::string AtmosphereError(const std::string& contents) {
  const TempFile file(contents);
  std::string message = ErrorOf(LoadAtmosphereCsv, file.path());
  EXPECT_EQ(message.rfind(file.path(), 0), 0u) << message;
  return message;
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

// ------------------------------------------------------------------------------------------------
TEST(LoadAeroTableCsv, LoadsAGoodFile) {
  // Columns in any order with spaces around names and values, comments, blank lines, CRLF, one
  // optional column given and the others left out (0).
  const TempFile file(
      "# a comment\n"
      "\n"
      " CM , alpha_deg,CX ,  CZ, CMq\r\n"
      "  # indented comment\n"
      "0.1, 90, 0.3, 0.2, -0.25\r\n"
      "0.0, 180, 0.9, 0.0, +0.04\n"
      "\n"
      "-0.1, 270, 0.3, -0.2, -2.5e-1\n");
  const physics::AeroTable table = LoadAeroTableCsv(file.path());
  ASSERT_EQ(table.rows().size(), 3u);
  EXPECT_EQ(table.rows()[1].alpha_deg, 180);
  EXPECT_EQ(table.rows()[1].c.cx, 0.9);
  EXPECT_EQ(table.rows()[1].c.cmq, 0.04);
  EXPECT_EQ(table.rows()[2].c.cm, -0.1);
  EXPECT_EQ(table.rows()[2].c.cmq, -0.25);
  EXPECT_EQ(table.rows()[0].c.cz, 0.2);
  EXPECT_EQ(table.rows()[0].c.cxq, 0.0);
  EXPECT_EQ(table.rows()[0].c.czq, 0.0);
  EXPECT_EQ(table.rows()[0].c.clp, 0.0);
  EXPECT_NEAR(table.Evaluate(Rad(135)).cx, 0.6, 1e-12);
}

TEST(LoadAeroTableCsv, UnreadableFile) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "parasim_table_io_does_not_exist.csv").string();
  const std::string m = ErrorOf(LoadAeroTableCsv, path);
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "cannot open the file for reading");
  const std::string folder = ErrorOf(LoadAeroTableCsv, std::filesystem::temp_directory_path());
  EXPECT_CONTAINS(folder, "is a folder");
}

TEST(LoadAeroTableCsv, UnknownColumn) {
  const std::string m = AeroError("# header next\nalpha_deg,CX,CZ,CM,CL\n180,0.9,0,0,0\n");
  EXPECT_CONTAINS(m, ":2: CL: unknown column");
  EXPECT_CONTAINS(m, "allowed: alpha_deg, CX, CZ, CM, CXq, CZq, CMq, Clp");
  // Names are case-sensitive.
  EXPECT_CONTAINS(AeroError("alpha_deg,cx,CZ,CM\n"), ":1: cx: unknown column");
}

TEST(LoadAeroTableCsv, ColumnGivenTwice) {
  const std::string m = AeroError("alpha_deg,CX,CZ,CM,CX\n");
  EXPECT_CONTAINS(m, ":1: CX: column given twice");
  EXPECT_CONTAINS(m, "alpha_deg, CX, CZ, CM, CXq, CZq, CMq, Clp");
}

TEST(LoadAeroTableCsv, MissingRequiredColumn) {
  const std::string m = AeroError("\n\nalpha_deg,CX,CZ,CMq\n180,0.9,0,0\n");
  EXPECT_CONTAINS(m, ":3: CM: missing required column");
  EXPECT_CONTAINS(m, "required: alpha_deg, CX, CZ, CM");
}

TEST(LoadAeroTableCsv, WrongNumberOfFields) {
  const std::string m = AeroError("alpha_deg,CX,CZ,CM\n90,0.3,0.2,0.1\n180,0.9,0\n");
  EXPECT_CONTAINS(m, ":3: wrong number of fields");
  EXPECT_CONTAINS(m, "expected 4 (alpha_deg, CX, CZ, CM), got 3");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,0.3,0.2,0.1,\n"), ":2: wrong number");
}

TEST(LoadAeroTableCsv, NotANumber) {
  const std::string m = AeroError("alpha_deg,CX,CZ,CM\n90,0.3,1.2x,0.1\n");
  EXPECT_CONTAINS(m, ":2: CZ: not a number: '1.2x'");
  EXPECT_CONTAINS(m, "allowed: a decimal number");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,,0.2,0.1\n"), ":2: CX: not a number: ''");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,0.3,0.2,0x1\n"), ":2: CM: not a number");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,0.3,0.2,1 2\n"), ":2: CM: not a number");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,0.3,0.2,1e999\n"),
                  ":2: CM: '1e999' is out of the range");
}

TEST(LoadAeroTableCsv, NanAndInf) {
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,nan,0.2,0.1\n"),
                  ":2: CX: must be a finite number, got 'nan'");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,0.3,-inf,0.1\n"),
                  ":2: CZ: must be a finite number, got '-inf'");
}

TEST(LoadAeroTableCsv, AlphaMustIncreaseStrictly) {
  const std::string m = AeroError("alpha_deg,CX,CZ,CM\n# one\n125,0.9,0,0\n# two\n120,0.9,0,0\n");
  EXPECT_CONTAINS(m, ":5: alpha_deg: must increase strictly, got 120 after 125");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM\n90,0.9,0,0\n90.0,0.9,0,0\n"),
                  ":3: alpha_deg: must increase strictly, got 90.0 after 90");
}

TEST(LoadAeroTableCsv, AlphaMustBeInZeroTo360) {
  const std::string m = AeroError("alpha_deg,CX,CZ,CM\n-10,0.9,0,0\n");
  EXPECT_CONTAINS(m, ":2: alpha_deg: must be in [0, 360] deg");
  EXPECT_CONTAINS(m, "got -10");
}

TEST(LoadAeroTableCsv, EmptyTable) {
  const std::string header_only = AeroError("# nothing\nalpha_deg,CX,CZ,CM\n\n");
  EXPECT_CONTAINS(header_only, ":2: empty table");
  EXPECT_CONTAINS(header_only, "at least two rows");
  const std::string nothing = AeroError("# only a comment\n");
  EXPECT_CONTAINS(nothing, "empty table: needs a header row");
  EXPECT_CONTAINS(nothing, "required: alpha_deg, CX, CZ, CM");
}

TEST(LoadAeroTableCsv, LateralColumnsAreHeldOnlyWhenGiven) {
  // Cnr and Cnbeta given, CYbeta, Clbeta and CD left out: only the given ones are held
  // (docs/tables-format.md, "Lateral columns"), linear in alpha between rows like the others.
  const TempFile file(
      "alpha_deg,CX,CZ,CM,Cnr,Cnbeta\n"
      "150,0.8,0.1,0.02,-0.10,0.05\n"
      "210,0.8,-0.1,-0.02,-0.30,0.15\n");
  const physics::AeroTable table = LoadAeroTableCsv(file.path());
  EXPECT_TRUE(table.lateral_columns().cnr);
  EXPECT_TRUE(table.lateral_columns().cn_beta);
  EXPECT_FALSE(table.lateral_columns().cy_beta);
  EXPECT_FALSE(table.lateral_columns().cl_beta);
  EXPECT_FALSE(table.lateral_columns().cd);
  // At 165 deg, a quarter of the way: -0.10 + 0.25 (-0.20), 0.05 + 0.25 (0.10).
  const physics::LateralDerivatives d = table.EvaluateLateral(Rad(165));
  EXPECT_NEAR(d.cnr, -0.15, 1e-12);
  EXPECT_NEAR(d.cn_beta, 0.075, 1e-12);
  EXPECT_EQ(d.cy_beta, 0.0);
  EXPECT_EQ(d.cd, 0.0);
  // Without any lateral column nothing is held.
  const TempFile plain("alpha_deg,CX,CZ,CM\n150,0.8,0.1,0.02\n210,0.8,-0.1,-0.02\n");
  EXPECT_FALSE(LoadAeroTableCsv(plain.path()).lateral_columns().any());
}

TEST(LoadAeroTableCsv, MalformedLateralColumnsNameFileLineAndColumn) {
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM,CYbeta\n150,0.8,0.1,0.02,-0.5\n"
                            "210,0.8,-0.1,-0.02,abc\n"),
                  ":3: CYbeta: not a number: 'abc'");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM,Clbeta\n150,0.8,0.1,0.02,nan\n"),
                  ":2: Clbeta: must be a finite number");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM,Cnr,Cnr\n"), ":1: Cnr: column given twice");
  // Misspelt: the allowed list names the lateral columns too.
  const std::string m = AeroError("alpha_deg,CX,CZ,CM,CNr\n");
  EXPECT_CONTAINS(m, ":1: CNr: unknown column");
  EXPECT_CONTAINS(m, "Cnr, CYbeta, Clbeta, Cnbeta, CD");
  EXPECT_CONTAINS(AeroError("alpha_deg,CX,CZ,CM,CD\n150,0.8,0.1,0.02\n"),
                  ":2: wrong number of fields: expected 5");
}

// ------------------------------------------------------------------------------------------------
std::string Aero2DError(const std::string& contents) {
  const TempFile file(contents);
  std::string message = ErrorOf(LoadAeroTable2DCsv, file.path());
  EXPECT_EQ(message.rfind(file.path(), 0), 0u) << message;
  return message;
}

TEST(LoadAeroTable2DCsv, LoadsARectangularGridAndInterpolatesBilinearly) {
  // Optional rate columns: Cnr given, the others 0. Comments between groups are allowed.
  const TempFile file(
      "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn,Cnr\n"
      "160,-10,1.0,0.2,0.1,0.01,0.03,-0.02,-0.1\n"
      "160, 10,1.2,-0.2,0.1,-0.01,0.03,0.02,-0.2\n"
      "# next alpha\n"
      "200,-10,1.4,0.2,-0.1,0.01,-0.03,-0.02,-0.3\n"
      "200, 10,2.0,-0.2,-0.1,-0.01,-0.03,0.02,-0.6\n");
  const physics::AeroTable2D table = LoadAeroTable2DCsv(file.path());
  ASSERT_EQ(table.alpha_deg().size(), 2u);
  ASSERT_EQ(table.beta_deg().size(), 2u);
  EXPECT_EQ(table.Node(1, 0).cx, 1.4);
  EXPECT_EQ(table.Node(0, 1).cnr, -0.2);
  EXPECT_EQ(table.Node(0, 1).cmq, 0.0);
  // At (170, 5) deg: t_alpha = 1/4, t_beta = 3/4. By hand, CX = (1 - 1/4)(1/4) 1.0 +
  // (1 - 1/4)(3/4) 1.2 + (1/4)(1/4) 1.4 + (1/4)(3/4) 2.0 = 0.1875 + 0.675 + 0.0875 + 0.375.
  const physics::CoupledCoefficients c = table.Evaluate(Rad(170), Rad(5));
  EXPECT_NEAR(c.cx, 1.325, 1e-12);
  // Cnr: 0.1875 (-0.1) + 0.5625 (-0.2) + 0.0625 (-0.3) + 0.1875 (-0.6) = -0.2625.
  EXPECT_NEAR(c.cnr, -0.2625, 1e-12);
  EXPECT_NEAR(c.cy, -0.1, 1e-12);   // linear in beta only
  EXPECT_NEAR(c.cm, 0.015, 1e-12);  // linear in alpha only
  EXPECT_TRUE(table.Covers(Rad(170), Rad(5)));
  // Outside the grid the angles clamp (and Covers says so).
  EXPECT_FALSE(table.Covers(Rad(170), Rad(30)));
  EXPECT_FALSE(table.Covers(Rad(100), Rad(0)));
  EXPECT_NEAR(table.Evaluate(Rad(100), Rad(30)).cx, 1.2, 1e-12);
}

TEST(LoadAeroTable2DCsv, MissingColumn) {
  const std::string m = Aero2DError("alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm\n");
  EXPECT_CONTAINS(m, ":1: Cn: missing required column");
  EXPECT_CONTAINS(m, "required: alpha_deg, beta_deg, CX, CY, CZ, Cl, Cm, Cn");
  EXPECT_CONTAINS(Aero2DError("alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn,CMq\n"),
                  "allowed: alpha_deg, beta_deg, CX, CY, CZ, Cl, Cm, Cn, CXq, CZq, Cmq, CYr, "
                  "Cnr, Clp");
}

TEST(LoadAeroTable2DCsv, NonRectangularGrid) {
  const std::string h = "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn\n";
  // The second group stops short of the first group's beta axis.
  const std::string short_group = Aero2DError(h +
                                              "160,-10,1,0,0,0,0,0\n"
                                              "160,0,1,0,0,0,0,0\n"
                                              "160,10,1,0,0,0,0,0\n"
                                              "200,-10,1,0,0,0,0,0\n"
                                              "200,0,1,0,0,0,0,0\n"
                                              "240,-10,1,0,0,0,0,0\n");
  EXPECT_CONTAINS(short_group,
                  ":6: beta_deg: non-rectangular grid: the rows of alpha_deg 200 end "
                  "at beta_deg 0");
  EXPECT_CONTAINS(short_group, "3 values, -10 to 10");
  EXPECT_CONTAINS(short_group, "grouped by alpha_deg in increasing order");
  // A different beta value in a later group.
  EXPECT_CONTAINS(Aero2DError(h + "160,-10,1,0,0,0,0,0\n"
                                  "160,10,1,0,0,0,0,0\n"
                                  "200,-10,1,0,0,0,0,0\n"
                                  "200,5,1,0,0,0,0,0\n"),
                  ":5: beta_deg: non-rectangular grid: expected beta_deg 10, got 5");
  // A group too long.
  EXPECT_CONTAINS(Aero2DError(h + "160,-10,1,0,0,0,0,0\n"
                                  "160,10,1,0,0,0,0,0\n"
                                  "200,-10,1,0,0,0,0,0\n"
                                  "200,10,1,0,0,0,0,0\n"
                                  "200,20,1,0,0,0,0,0\n"),
                  ":6: beta_deg: non-rectangular grid: expected a new alpha_deg after beta_deg 10");
  // The last group short, at the end of the file.
  EXPECT_CONTAINS(Aero2DError(h + "160,-10,1,0,0,0,0,0\n"
                                  "160,10,1,0,0,0,0,0\n"
                                  "200,-10,1,0,0,0,0,0\n"),
                  ":4: beta_deg: non-rectangular grid: the rows of alpha_deg 200 end at beta_deg "
                  "-10 (end of file)");
  // One alpha (or one beta) is no grid.
  EXPECT_CONTAINS(Aero2DError(h + "160,-10,1,0,0,0,0,0\n160,10,1,0,0,0,0,0\n"),
                  ":2: a 2-D table needs two alpha_deg values or more and two beta_deg values or "
                  "more, got 1 and 2");
  EXPECT_CONTAINS(Aero2DError(h + "160,0,1,0,0,0,0,0\n200,0,1,0,0,0,0,0\n"), "got 2 and 1");
}

TEST(LoadAeroTable2DCsv, UnsortedAxes) {
  const std::string h = "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn\n";
  const std::string alpha = Aero2DError(h +
                                        "200,-10,1,0,0,0,0,0\n"
                                        "200,10,1,0,0,0,0,0\n"
                                        "160,-10,1,0,0,0,0,0\n"
                                        "160,10,1,0,0,0,0,0\n");
  EXPECT_CONTAINS(alpha, ":4: alpha_deg: must not decrease, got 160 after 200");
  EXPECT_CONTAINS(alpha, "rectangular grid");
  EXPECT_CONTAINS(Aero2DError(h + "160,10,1,0,0,0,0,0\n"
                                  "160,-10,1,0,0,0,0,0\n"),
                  ":3: beta_deg: must increase strictly within the rows of alpha_deg 160, got -10 "
                  "after 10");
  EXPECT_CONTAINS(Aero2DError(h + "160,95,1,0,0,0,0,0\n"),
                  ":2: beta_deg: must be in [-90, 90] deg");
  EXPECT_CONTAINS(Aero2DError(h + "361,0,1,0,0,0,0,0\n"), ":2: alpha_deg: must be in [0, 360]");
}

// ------------------------------------------------------------------------------------------------
TEST(LoadAtmosphereCsv, LoadsAGoodFileAndFillsOptionalColumns) {
  const TempFile file(
      "# flight-day profile\n"
      "speed_of_sound_m_s, altitude_m, density_kg_m3, temperature_K\n"
      "340.29, 0, 1.225, 288.15\n"
      "332.53, 2000, 1.00655, 275.154\n");
  const std::vector<physics::AtmosphereSample> s = LoadAtmosphereCsv(file.path());
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].altitude_m, 2000);
  EXPECT_EQ(s[1].density_kg_m3, 1.00655);
  EXPECT_EQ(s[1].speed_of_sound_m_s, 332.53);
  EXPECT_EQ(s[1].temperature_K, 275.154);
  // Pressure left out: p = rho R T.
  EXPECT_NEAR(s[0].pressure_Pa, 101325, 1.0);

  const TempFile minimal(
      "altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1.225,340.294\n1000,1.112,336.43\n");
  const physics::AtmosphereSample m = LoadAtmosphereCsv(minimal.path()).at(0);
  EXPECT_NEAR(m.temperature_K, 288.15, 0.01);  // a^2 / (gamma R)
  EXPECT_NEAR(m.pressure_Pa, 101325, 10.0);
}

TEST(LoadAtmosphereCsv, UnknownAndMissingColumns) {
  const std::string unknown = AtmosphereError("altitude_m,density,speed_of_sound_m_s\n");
  EXPECT_CONTAINS(unknown, ":1: density: unknown column");
  EXPECT_CONTAINS(unknown,
                  "allowed: altitude_m, density_kg_m3, speed_of_sound_m_s, pressure_Pa, "
                  "temperature_K");
  const std::string missing = AtmosphereError("altitude_m,density_kg_m3\n0,1.2\n");
  EXPECT_CONTAINS(missing, ":1: speed_of_sound_m_s: missing required column");
  EXPECT_CONTAINS(missing, "required: altitude_m, density_kg_m3, speed_of_sound_m_s");
}

TEST(LoadAtmosphereCsv, AltitudeMustIncreaseStrictly) {
  EXPECT_CONTAINS(AtmosphereError("altitude_m,density_kg_m3,speed_of_sound_m_s\n"
                                  "0,1.2,340\n1000,1.1,336\n500,1.15,338\n"),
                  ":4: altitude_m: must increase strictly, got 500 after 1000");
}

TEST(LoadAtmosphereCsv, NonPositiveDensityOrSpeedOfSound) {
  EXPECT_CONTAINS(AtmosphereError("altitude_m,density_kg_m3,speed_of_sound_m_s\n"
                                  "0,1.2,340\n1000,0,336\n"),
                  ":3: density_kg_m3: must be positive (> 0), got 0");
  EXPECT_CONTAINS(AtmosphereError("altitude_m,density_kg_m3,speed_of_sound_m_s\n"
                                  "0,1.2,-340\n"),
                  ":2: speed_of_sound_m_s: must be positive (> 0), got -340");
  EXPECT_CONTAINS(AtmosphereError("altitude_m,density_kg_m3,speed_of_sound_m_s,temperature_K\n"
                                  "0,1.2,340,-1\n"),
                  ":2: temperature_K: must be positive (> 0), got -1");
}

TEST(LoadAtmosphereCsv, NotANumberNanInfWrongFieldsAndEmpty) {
  const std::string header = "altitude_m,density_kg_m3,speed_of_sound_m_s\n";
  EXPECT_CONTAINS(AtmosphereError(header + "0,1.2kg,340\n"),
                  ":2: density_kg_m3: not a number: '1.2kg'");
  EXPECT_CONTAINS(AtmosphereError(header + "0,1.2,inf\n"),
                  ":2: speed_of_sound_m_s: must be a finite number, got 'inf'");
  EXPECT_CONTAINS(AtmosphereError(header + "NaN,1.2,340\n"),
                  ":2: altitude_m: must be a finite number, got 'NaN'");
  EXPECT_CONTAINS(AtmosphereError(header + "0,1.2\n"),
                  ":2: wrong number of fields: expected 3 (altitude_m, density_kg_m3, "
                  "speed_of_sound_m_s), got 2");
  EXPECT_CONTAINS(AtmosphereError(header), ":1: empty table");
}

// ------------------------------------------------------------------------------------------------
TEST(LoadCanopyAeroTableCsv, LoadsAGoodFileWithCmqLeftOut) {
  const TempFile file(
      "# canopy\n"
      " CN, alpha_deg , CT,CM\r\n"
      "0, 0, 0.55, 0\n"
      "# between rows\n"
      "0.3, 90, 0, -0.25\n"
      "0, 180, -0.25, 0\n");
  const physics::CanopyAeroTable table = LoadCanopyAeroTableCsv(file.path());
  ASSERT_EQ(table.rows().size(), 3u);
  EXPECT_EQ(table.rows()[0].c.ct, 0.55);
  EXPECT_EQ(table.rows()[1].alpha_deg, 90);
  EXPECT_EQ(table.rows()[1].c.cn, 0.3);
  EXPECT_EQ(table.rows()[1].c.cm, -0.25);
  EXPECT_EQ(table.rows()[2].c.ct, -0.25);
  for (const physics::CanopyAeroRow& row : table.rows()) EXPECT_EQ(row.c.cmq, 0.0);
  EXPECT_NEAR(table.Evaluate(Rad(45)).cm, -0.125, 1e-12);

  const TempFile with_cmq("alpha_deg,CT,CN,CM,CMq\n0,0.6,0,0,-0.1\n90,0,0.3,-0.3,-0.1\n");
  EXPECT_EQ(LoadCanopyAeroTableCsv(with_cmq.path()).rows()[0].c.cmq, -0.1);
}

TEST(LoadCanopyAeroTableCsv, UnknownColumn) {
  const std::string m = CanopyError("# c\nalpha_deg,CT,CN,CM,CX\n0,0.5,0,0,0\n");
  EXPECT_CONTAINS(m, ":2: CX: unknown column");
  EXPECT_CONTAINS(m, "allowed: alpha_deg, CT, CN, CM, CMq");
}

TEST(LoadCanopyAeroTableCsv, MissingRequiredColumn) {
  const std::string m = CanopyError("alpha_deg,CT,CM\n0,0.5,0\n");
  EXPECT_CONTAINS(m, ":1: CN: missing required column");
  EXPECT_CONTAINS(m, "required: alpha_deg, CT, CN, CM");
}

TEST(LoadCanopyAeroTableCsv, BadNumber) {
  const std::string m = CanopyError("alpha_deg,CT,CN,CM\n0,0.5,0,0\n5,0.5,0.0.1,0\n");
  EXPECT_CONTAINS(m, ":3: CN: not a number: '0.0.1'");
  EXPECT_CONTAINS(m, "allowed: a decimal number");
  EXPECT_CONTAINS(CanopyError("alpha_deg,CT,CN,CM,CMq\n0,0.5,0,0,inf\n"),
                  ":2: CMq: must be a finite number, got 'inf'");
}

TEST(LoadCanopyAeroTableCsv, AlphaMustIncreaseStrictly) {
  const std::string m = CanopyError("alpha_deg,CT,CN,CM\n0,0.5,0,0\n10,0.5,0,0\n# x\n5,0.5,0,0\n");
  EXPECT_CONTAINS(m, ":5: alpha_deg: must increase strictly, got 5 after 10");
  EXPECT_CONTAINS(CanopyError("alpha_deg,CT,CN,CM\n10,0.5,0,0\n10.0,0.5,0,0\n"),
                  ":3: alpha_deg: must increase strictly, got 10.0 after 10");
}

TEST(LoadCanopyAeroTableCsv, AlphaMustBeInZeroTo180) {
  const std::string above = CanopyError("alpha_deg,CT,CN,CM\n0,0.5,0,0\n190,-0.2,0,0\n");
  EXPECT_CONTAINS(above, ":3: alpha_deg: must be in [0, 180] deg");
  EXPECT_CONTAINS(above, "got 190");
  EXPECT_CONTAINS(CanopyError("alpha_deg,CT,CN,CM\n-5,0.5,0,0\n"),
                  ":2: alpha_deg: must be in [0, 180] deg (total angle of attack");
}

TEST(LoadCanopyAeroTableCsv, EmptyTable) {
  EXPECT_CONTAINS(CanopyError("alpha_deg,CT,CN,CM\n"), ":1: empty table");
  EXPECT_CONTAINS(CanopyError("# nothing\n"), "required: alpha_deg, CT, CN, CM");
}

// ------------------------------------------------------------------------------------------------
// The shipped default canopy tables (config/aero/*.csv, scripts/make_canopy_aero_tables.py):
// statically stable, C_T0 in the published C_D0 range of the canopy type (Knacke, "Parachute
// Recovery Systems Design Manual", Table 5-2).
struct DefaultCanopy {
  const char* file;
  double ct0_min, ct0_max;
};

class DefaultCanopyTable : public ::testing::TestWithParam<DefaultCanopy> {
 protected:
  static physics::CanopyAeroTable Load() {
    return LoadCanopyAeroTableCsv(std::string(PARASIM_SOURCE_DIR) + "/config/aero/" +
                                  GetParam().file);
  }
  const physics::CanopyAeroTable table_ = Load();
};

TEST_P(DefaultCanopyTable, Covers0To180Degrees) {
  EXPECT_EQ(table_.rows().front().alpha_deg, 0);
  EXPECT_EQ(table_.rows().back().alpha_deg, 180);
}

TEST_P(DefaultCanopyTable, AxialForceOnTheAxisIsInThePublishedDragRange) {
  const physics::CanopyCoefficients c0 = table_.Evaluate(0.0);
  EXPECT_GE(c0.ct, GetParam().ct0_min);
  EXPECT_LE(c0.ct, GetParam().ct0_max);
  EXPECT_EQ(c0.cn, 0.0);
  // Opposes travel in every direction: C_T > 0 below 90 deg, < 0 (force along +x) above.
  for (const physics::CanopyAeroRow& row : table_.rows()) {
    if (row.alpha_deg < 90) {
      EXPECT_GT(row.c.ct, 0.0) << row.alpha_deg;
    }
    if (row.alpha_deg > 90) {
      EXPECT_LT(row.c.ct, 0.0) << row.alpha_deg;
    }
  }
}

TEST_P(DefaultCanopyTable, StaticallyStableWithOneTrimAtZero) {
  const auto& rows = table_.rows();
  EXPECT_EQ(rows.front().c.cm, 0.0);
  // dC_m/dalpha at 0 over the first row, per degree: stable, -0.003 to -0.006 /deg.
  const double slope_per_deg =
      (rows[1].c.cm - rows[0].c.cm) / (rows[1].alpha_deg - rows[0].alpha_deg);
  EXPECT_LE(slope_per_deg, -0.0029);
  EXPECT_GE(slope_per_deg, -0.0061);
  // C_m < 0 strictly between 0 and 180 deg: every disturbance turns the canopy back to 0.
  for (std::size_t i = 1; i + 1 < rows.size(); ++i)
    EXPECT_LT(rows[i].c.cm, 0.0) << rows[i].alpha_deg;
  for (const physics::CanopyAeroRow& row : rows) EXPECT_LE(row.c.cmq, 0.0) << row.alpha_deg;
}

INSTANTIATE_TEST_SUITE_P(Shipped, DefaultCanopyTable,
                         ::testing::Values(DefaultCanopy{"drogue_conical_ribbon.csv", 0.50, 0.55},
                                           DefaultCanopy{"main_slotted.csv", 0.56, 0.65}),
                         [](const ::testing::TestParamInfo<DefaultCanopy>& param) {
                           return param.index == 0 ? std::string("DrogueConicalRibbon")
                                                   : std::string("MainSlotted");
                         });

// ------------------------------------------------------------------------------------------------
// The project's synthetic ARD capsule table (config/aero/ard_capsule.csv,
// scripts/make_ard_aero_table.py).
class ArdCapsuleTable : public ::testing::Test {
 protected:
  static physics::AeroTable Load() {
    return LoadAeroTableCsv(std::string(PARASIM_SOURCE_DIR) + "/config/aero/ard_capsule.csv");
  }
  const physics::AeroTable table_ = Load();
};

TEST_F(ArdCapsuleTable, Covers90To270DegreesEvery2Point5) {
  ASSERT_EQ(table_.rows().size(), 73u);
  EXPECT_EQ(table_.rows().front().alpha_deg, 90);
  EXPECT_EQ(table_.rows().back().alpha_deg, 270);
}

TEST_F(ArdCapsuleTable, ReproducesThePublishedMach04TrimPoint) {
  // ARD.md: Apollo, Mach 0.40, alpha_trim 167.17 deg, CL 0.2440, CD 0.8531.
  const double alpha = Rad(167.17);
  const physics::LongitudinalCoefficients c = table_.Evaluate(alpha);
  const double cl = c.cx * std::sin(alpha) - c.cz * std::cos(alpha);
  const double cd = -c.cx * std::cos(alpha) - c.cz * std::sin(alpha);
  EXPECT_NEAR(cl, 0.244, 0.02);
  EXPECT_NEAR(cd, 0.853, 0.02);
  // With the CG offset by +0.04 d in body z, C_M(cg) = C_M(ref) - C_X (z_cg - z_ref) = 0 there.
  EXPECT_NEAR(c.cm - c.cx * 0.04, 0.0, 1e-3);
  // Mildly dynamically unstable near trim.
  EXPECT_GT(c.cmq, 0.0);
}

TEST_F(ArdCapsuleTable, StaticallyStableAbout180AtTheReferenceCg) {
  const physics::AeroTableRow& middle = table_.rows()[36];
  ASSERT_EQ(middle.alpha_deg, 180);
  EXPECT_EQ(middle.c.cm, 0.0);
  EXPECT_EQ(middle.c.cz, 0.0);
  EXPECT_NEAR(table_.Evaluate(kPi).cm, 0.0, 1e-12);
  for (double deg = 92.5; deg < 270; deg += 2.5) {
    const double cm = table_.Evaluate(Rad(deg)).cm;
    if (deg < 180) {
      EXPECT_GT(cm, 0.0) << deg;  // nose-up moment, back towards 180 deg
    } else if (deg > 180) {
      EXPECT_LT(cm, 0.0) << deg;
    }
    EXPECT_LE(std::abs(cm), 0.165) << deg;
  }
}

TEST_F(ArdCapsuleTable, UpperHalfMirrorsTheLowerHalf) {
  const auto& rows = table_.rows();
  for (std::size_t i = 0, j = rows.size() - 1; i < j; ++i, --j) {
    SCOPED_TRACE(rows[i].alpha_deg);
    EXPECT_EQ(rows[i].alpha_deg - 180, 180 - rows[j].alpha_deg);
    EXPECT_EQ(rows[i].c.cx, rows[j].c.cx);    // even
    EXPECT_EQ(rows[i].c.cz, -rows[j].c.cz);   // odd
    EXPECT_EQ(rows[i].c.cm, -rows[j].c.cm);   // odd
    EXPECT_EQ(rows[i].c.cmq, rows[j].c.cmq);  // even
    EXPECT_EQ(rows[i].c.cxq, 0.0);
    EXPECT_EQ(rows[i].c.czq, 0.0);
    EXPECT_EQ(rows[i].c.clp, rows[j].c.clp);
  }
}

// The text entry points (what the loaders read from the file): the same tables, and messages
// that name the origin given.
TEST(TableIoTest, TablesParseFromTextAsFromTheirFile) {
  const std::string aero = "alpha_deg,CX,CZ,CM\n150,1.0,0.1,0.01\n210,1.2,-0.1,-0.01\n";
  const TempFile file(aero);
  const physics::AeroTable from_file = LoadAeroTableCsv(file.path());
  const physics::AeroTable from_text = ParseAeroTableCsv(aero, "inline.csv");
  for (const double alpha_deg : {150.0, 170.0, 195.5, 210.0}) {
    EXPECT_EQ(from_text.Evaluate(Rad(alpha_deg)).cx, from_file.Evaluate(Rad(alpha_deg)).cx);
    EXPECT_EQ(from_text.Evaluate(Rad(alpha_deg)).cm, from_file.Evaluate(Rad(alpha_deg)).cm);
  }
  const std::string bad = "alpha_deg,CT,CN,CM\n0,1,0,0\n0,1,0,0\n";
  const std::string message =
      ErrorOf([&](const std::string&) { ParseCanopyAeroTableCsv(bad, "canopy.csv"); }, "");
  EXPECT_EQ(message.rfind("canopy.csv:3: alpha_deg: must increase strictly", 0), 0u) << message;
  EXPECT_EQ(ParseAtmosphereCsv("altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1.2,340\n"
                               "1000,1.1,336\n",
                               "air.csv")
                .size(),
            2u);
  const std::string grid = "alpha_deg,beta_deg,CX,CY,CZ,Cl,Cm,Cn\n0,-5,1,0,0,0,0,0\n";
  const std::string grid_message =
      ErrorOf([&](const std::string&) { ParseAeroTable2DCsv(grid, "grid.csv"); }, "");
  EXPECT_EQ(grid_message.rfind("grid.csv:", 0), 0u) << grid_message;
}

TEST(LoadWindProfileCsv, ReadsTheRowsAndLeavesAMissingComponentAtZero) {
  const TempFile file("# sounding\naltitude_m, east_m_s\n0, 5\n3000, 20.5\n");
  const std::vector<physics::WindSample> s = LoadWindProfileCsv(file.path());
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].altitude_m, 3000);
  EXPECT_EQ(s[1].east_m_s, 20.5);
  EXPECT_EQ(s[1].north_m_s, 0);
  const TempFile down("altitude_m,north_m_s\n100,1\n50,2\n");
  EXPECT_CONTAINS(ErrorOf(LoadWindProfileCsv, down.path()),
                  ":3: altitude_m: must increase strictly, got 50 after 100");
  const TempFile speed("altitude_m,speed_m_s\n0,1\n");
  EXPECT_CONTAINS(ErrorOf(LoadWindProfileCsv, speed.path()), "speed_m_s: unknown column");
}

}  // namespace
}  // namespace parasim::mission
