// Reading the CSV tables a mission refers to. Formats in docs/tables-format.md.
// Every function throws parasim::InputError naming the file, the line, the column and what is
// allowed (e.g. "capsule.csv:14: alpha_deg: must increase strictly, got 120 after 125").
#pragma once

#include <string>
#include <vector>

#include "physics/aero_table.h"
#include "physics/aero_table_2d.h"
#include "physics/atmosphere.h"
#include "physics/canopy_aero.h"
#include "physics/wind.h"

namespace parasim::mission {

/// Aerodynamic table: header row with column names, '#' comment lines allowed.
/// Required columns: alpha_deg, CX, CZ, CM; optional: CXq, CZq, CMq, Clp (missing: 0) and the
/// lateral columns Cnr, CYbeta, Clbeta, Cnbeta, CD (missing: not held, see
/// physics::LateralColumns).
physics::AeroTable LoadAeroTableCsv(const std::string& path);

/// Two-dimensional payload table (physics/aero_table_2d.h): columns alpha_deg, beta_deg, CX, CY,
/// CZ, Cl, Cm, Cn required; CXq, CZq, Cmq, CYr, Cnr, Clp optional (missing: 0). Rows grouped by
/// alpha_deg in increasing order, each group with the same strictly increasing beta_deg values:
/// a rectangular grid of two values or more on each axis.
physics::AeroTable2D LoadAeroTable2DCsv(const std::string& path);

/// Canopy aerodynamic table (physics/canopy_aero.h): header row with column names, '#' comment
/// lines allowed. Required columns: alpha_deg (total angle of attack, [0, 180] deg, strictly
/// increasing), CT, CN, CM; optional: CMq (missing: 0).
physics::CanopyAeroTable LoadCanopyAeroTableCsv(const std::string& path);

/// Tabulated atmosphere: columns altitude_m, density_kg_m3, speed_of_sound_m_s required;
/// pressure_Pa, temperature_K optional.
std::vector<physics::AtmosphereSample> LoadAtmosphereCsv(const std::string& path);

/// Wind profile (a campaign's `wind.profile` set, docs/campaign.md): column altitude_m required
/// (strictly increasing), north_m_s and east_m_s optional (missing: 0); the rows of a mission's
/// `environment.wind`.
std::vector<physics::WindSample> LoadWindProfileCsv(const std::string& path);

// The same from the text of a table (what the functions above read from the file, a regular file
// of at most kMaxTableFileBytes: common/text_file.h); `origin` names it in messages.
physics::AeroTable ParseAeroTableCsv(const std::string& text, const std::string& origin);
physics::AeroTable2D ParseAeroTable2DCsv(const std::string& text, const std::string& origin);
physics::CanopyAeroTable ParseCanopyAeroTableCsv(const std::string& text,
                                                 const std::string& origin);
std::vector<physics::AtmosphereSample> ParseAtmosphereCsv(const std::string& text,
                                                          const std::string& origin);
std::vector<physics::WindSample> ParseWindProfileCsv(const std::string& text,
                                                     const std::string& origin);

}  // namespace parasim::mission
