// libFuzzer harness of the CSV table readers (server/mission/table_io.h): the payload's
// aerodynamic tables (1-D and 2-D), the canopy tables and the tabulated atmosphere, parsed from
// text as they are from a file. A table that loads is then evaluated across and beyond its range,
// as a simulation would. The contract: bad text is an InputError naming the table, the line and
// the column; nothing else may come out (another exception, a crash, a sanitizer report).
//
// Input: one byte choosing the reader (its value modulo 4: 0 aero, 1 aero 2-D, 2 canopy,
// 3 atmosphere), then the table's text.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "input_error.h"
#include "mission/table_io.h"

namespace {

using namespace parasim;

constexpr double kDeg = 3.14159265358979323846 / 180;

// A few angles (rad) inside, at the ends of and outside every table's range.
constexpr double kAnglesDeg[] = {-400, -180, -90,   -10, 0,   1e-9, 45,
                                 90,   135,  179.9, 180, 270, 360,  400};

void Evaluate(const physics::AeroTable& table) {
  for (const double a : kAnglesDeg) {
    (void)table.Evaluate(a * kDeg);
    (void)table.EvaluateLateral(a * kDeg);
    (void)table.Covers(a * kDeg);
  }
}

void Evaluate(const physics::AeroTable2D& table) {
  for (const double a : kAnglesDeg) {
    for (const double b : {-100.0, -90.0, -5.0, 0.0, 5.0, 90.0, 100.0}) {
      (void)table.Evaluate(a * kDeg, b * kDeg);
      (void)table.Covers(a * kDeg, b * kDeg);
    }
  }
}

void Evaluate(const physics::CanopyAeroTable& table) {
  for (const double a : kAnglesDeg) (void)table.Evaluate(a * kDeg);
}

void Evaluate(std::vector<physics::AtmosphereSample> samples) {
  const double lo = samples.front().altitude_m, hi = samples.back().altitude_m;
  const std::unique_ptr<physics::Atmosphere> air =
      physics::MakeTabulatedAtmosphere(std::move(samples));
  for (const double h : {lo - 1000, lo, 0.5 * (lo + hi), hi, hi + 1000}) (void)air->At(h);
  (void)air->KinkAltitudes();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 4) {
      case 0:
        Evaluate(mission::ParseAeroTableCsv(text, "fuzz.csv"));
        break;
      case 1:
        Evaluate(mission::ParseAeroTable2DCsv(text, "fuzz.csv"));
        break;
      case 2:
        Evaluate(mission::ParseCanopyAeroTableCsv(text, "fuzz.csv"));
        break;
      default:
        Evaluate(mission::ParseAtmosphereCsv(text, "fuzz.csv"));
        break;
    }
  } catch (const InputError& e) {
    // The contract: a clear error naming the table. Any other exception escapes and is a finding.
    fuzz::CheckNamesInput(e.what(), {"fuzz.csv:"});
  }
  return 0;
}
