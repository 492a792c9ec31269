// Reading the CSV tables a mission refers to (formats: docs/tables-format.md).
#include "mission/table_io.h"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/text_file.h"

namespace parasim::mission {
namespace {

// Used only to fill the optional atmosphere columns (a^2 = gamma R T, p = rho R T); the same
// constants as the U.S. Standard Atmosphere 1976 in physics/atmosphere.cc.
constexpr double kR_J_kgK = 287.05287;
constexpr double kGamma = 1.4;

struct ColumnSpec {
  const char* name;
  bool required;
};

std::string_view Trim(std::string_view s) {
  const auto is_space = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

/// The columns a table may have, in the order its loader indexes them.
struct Columns {
  const ColumnSpec* spec;
  std::size_t count;

  std::string Names(bool required_only) const {
    std::string out;
    for (std::size_t k = 0; k < count; ++k) {
      if (required_only && !spec[k].required) continue;
      if (!out.empty()) out += ", ";
      out += spec[k].name;
    }
    return out;
  }
};

/// The header row: which spec column each field of a line holds, and the names as written.
struct Header {
  int line = 0;
  std::vector<std::size_t> column_of_field;
  std::vector<std::string> names;
};

Header ParseHeader(const std::string& path, int line_no,
                   const std::vector<std::string_view>& fields, const Columns& columns) {
  Header header;
  header.line = line_no;
  std::vector<bool> seen(columns.count, false);
  for (const std::string_view name : fields) {
    std::size_t k = 0;
    while (k < columns.count && name != columns.spec[k].name) ++k;
    if (k == columns.count) {
      // The name as written, cut and escaped: a file that is not a table at all (a binary, some
      // other text) must not be echoed whole to the terminal.
      const std::string shown = name.empty() ? "column " + std::to_string(header.names.size() + 1)
                                             : Excerpt(std::string(name));
      throw InputError(FormatInputError(
          path, line_no, shown,
          "unknown column (names are case-sensitive); allowed: " + columns.Names(false)));
    }
    if (seen[k]) {
      throw InputError(FormatInputError(
          path, line_no, std::string(name),
          "column given twice; each of " + columns.Names(false) + " may appear at most once"));
    }
    seen[k] = true;
    header.column_of_field.push_back(k);
    header.names.emplace_back(name);
  }
  for (std::size_t k = 0; k < columns.count; ++k) {
    if (columns.spec[k].required && !seen[k]) {
      throw InputError(
          FormatInputError(path, line_no, columns.spec[k].name,
                           "missing required column; required: " + columns.Names(true) +
                               "; optional columns may be left out"));
    }
  }
  return header;
}

/// Parses the whole of text as a finite double (std::from_chars: no locale, no trailing garbage).
double ParseNumber(const std::string& path, int line_no, const std::string& column,
                   std::string_view text) {
  // from_chars takes no leading '+'; allow one before a digit or '.'.
  std::string_view digits = text;
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') {
    digits.remove_prefix(1);
  }
  double value = 0;
  const char* const end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || ec == std::errc::invalid_argument || ptr != end) {
    throw InputError(
        FormatInputError(path, line_no, column,
                         "not a number: '" + Excerpt(std::string(text)) +
                             "'; allowed: a decimal number such as 0.85, -12.5 or 1.2e-3"));
  }
  if (ec == std::errc::result_out_of_range) {
    throw InputError(
        FormatInputError(path, line_no, column,
                         "'" + Excerpt(std::string(text)) +
                             "' is out of the range of a double (about 1e-308 to 1e308)"));
  }
  if (!std::isfinite(value)) {
    throw InputError(FormatInputError(path, line_no, column,
                                      "must be a finite number, got '" + std::string(text) + "'"));
  }
  return value;
}

/// One data line: the values of the spec's columns (absent optional columns: nullopt) and the text
/// of each field as written, for messages.
struct Row {
  int line = 0;
  std::vector<std::optional<double>> values;
  std::vector<std::string> texts;
};

/// Reads CSV text whose columns are named in its header row (any order, names trimmed), skipping
/// blank lines and lines whose first non-blank character is '#'. Parses every field strictly as a
/// finite number. Throws InputError naming the table (path), line, column and what is allowed.
std::vector<Row> ReadCsv(const std::string& text, const std::string& path, const Columns& columns) {
  if (const TextFault nul = FindNulByte(text); nul.line > 0) {
    throw InputError(
        FormatInputError(path, nul.line, "",
                         "a NUL byte at column " + std::to_string(nul.column) +
                             ": a table is CSV text; is this a binary or a corrupted file?"));
  }

  std::optional<Header> header;
  std::vector<Row> rows;
  int line_no = 0;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line_text(text.data() + start, end - start);
    start = end + 1;
    ++line_no;
    const std::string_view line = Trim(line_text);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = SplitFields(line);
    if (!header) {
      header = ParseHeader(path, line_no, fields, columns);
      continue;
    }
    if (fields.size() != header->names.size()) {
      std::string names;
      for (const std::string& n : header->names) names += (names.empty() ? "" : ", ") + n;
      throw InputError(FormatInputError(path, line_no, "",
                                        "wrong number of fields: expected " +
                                            std::to_string(header->names.size()) + " (" + names +
                                            "), got " + std::to_string(fields.size())));
    }
    Row row;
    row.line = line_no;
    row.values.assign(columns.count, std::nullopt);
    row.texts.assign(columns.count, std::string());
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const std::size_t k = header->column_of_field[f];
      row.values[k] = ParseNumber(path, line_no, header->names[f], fields[f]);
      row.texts[k] = std::string(fields[f]);
    }
    rows.push_back(std::move(row));
  }
  if (!header) {
    throw InputError(FormatInputError(
        path, 0, "",
        "empty table: needs a header row naming the columns (required: " + columns.Names(true) +
            ") and at least two data rows"));
  }
  if (rows.empty()) {
    throw InputError(FormatInputError(path, header->line, "",
                                      "empty table: the header is not followed by any data row; "
                                      "a table needs at least two rows to interpolate between"));
  }
  return rows;
}

/// Throws unless there are two rows or more: one row cannot be interpolated (it would be a
/// constant in disguise; constant coefficients are written as such in the mission). Checked after
/// the rows' own values, whose errors come first.
void RequireTwoRows(const std::string& path, const std::vector<Row>& rows) {
  if (rows.size() < 2) {
    throw InputError(FormatInputError(
        path, rows.front().line, "",
        "only one data row; a table needs at least two rows to interpolate between"));
  }
}

/// Throws unless column k of every row increases strictly.
void RequireStrictlyIncreasing(const std::string& path, const std::vector<Row>& rows, std::size_t k,
                               const char* column) {
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (!(*rows[i].values[k] > *rows[i - 1].values[k])) {
      throw InputError(FormatInputError(
          path, rows[i].line, column,
          "must increase strictly, got " + rows[i].texts[k] + " after " + rows[i - 1].texts[k]));
    }
  }
}

/// Throws unless column k (if present) is positive on every row.
void RequirePositive(const std::string& path, const std::vector<Row>& rows, std::size_t k,
                     const char* column) {
  for (const Row& r : rows) {
    if (r.values[k] && !(*r.values[k] > 0.0)) {
      throw InputError(
          FormatInputError(path, r.line, column, "must be positive (> 0), got " + r.texts[k]));
    }
  }
}

// Every alpha_deg of a payload table in [0, 360] deg.
void RequireAlphaInCircle(const std::string& path, const std::vector<Row>& rows,
                          std::size_t alpha_column) {
  for (const Row& r : rows) {
    const double alpha_deg = *r.values[alpha_column];
    if (alpha_deg < 0.0 || alpha_deg > 360.0) {
      throw InputError(FormatInputError(
          path, r.line, "alpha_deg",
          "must be in [0, 360] deg (alpha = atan2(w, u), heat shield first near 180), got " +
              r.texts[alpha_column]));
    }
  }
}

}  // namespace

physics::AeroTable ParseAeroTableCsv(const std::string& text, const std::string& path) {
  enum : std::size_t {
    kAlpha,
    kCx,
    kCz,
    kCm,
    kCxq,
    kCzq,
    kCmq,
    kClp,
    kCnr,
    kCyBeta,
    kClBeta,
    kCnBeta,
    kCd
  };
  static constexpr ColumnSpec kColumns[] = {
      {"alpha_deg", true}, {"CX", true},      {"CZ", true},   {"CM", true},   {"CXq", false},
      {"CZq", false},      {"CMq", false},    {"Clp", false}, {"Cnr", false}, {"CYbeta", false},
      {"Clbeta", false},   {"Cnbeta", false}, {"CD", false},
  };
  const std::vector<Row> rows = ReadCsv(text, path, {kColumns, std::size(kColumns)});
  RequireAlphaInCircle(path, rows, kAlpha);
  RequireStrictlyIncreasing(path, rows, kAlpha, "alpha_deg");
  RequireTwoRows(path, rows);

  // A column is in the header or not: every row has it or none does (ReadCsv's field count).
  const auto held = [&rows](std::size_t k) { return rows.front().values[k].has_value(); };
  physics::LateralColumns lateral;
  lateral.cnr = held(kCnr);
  lateral.cy_beta = held(kCyBeta);
  lateral.cl_beta = held(kClBeta);
  lateral.cn_beta = held(kCnBeta);
  lateral.cd = held(kCd);

  std::vector<physics::AeroTableRow> table;
  std::vector<physics::LateralDerivatives> lateral_rows;
  table.reserve(rows.size());
  for (const Row& r : rows) {
    const auto v = [&r](std::size_t k) { return r.values[k].value_or(0.0); };
    physics::AeroTableRow row;
    row.alpha_deg = v(kAlpha);
    row.c.cx = v(kCx);
    row.c.cz = v(kCz);
    row.c.cm = v(kCm);
    row.c.cxq = v(kCxq);
    row.c.czq = v(kCzq);
    row.c.cmq = v(kCmq);
    row.c.clp = v(kClp);
    table.push_back(row);
    physics::LateralDerivatives d;
    d.cnr = v(kCnr);
    d.cy_beta = v(kCyBeta);
    d.cl_beta = v(kClBeta);
    d.cn_beta = v(kCnBeta);
    d.cd = v(kCd);
    lateral_rows.push_back(d);
  }
  if (!lateral.any()) return physics::AeroTable(std::move(table));
  return physics::AeroTable::WithLateral(std::move(table), std::move(lateral_rows), lateral);
}

physics::AeroTable2D ParseAeroTable2DCsv(const std::string& text, const std::string& path) {
  enum : std::size_t {
    kAlpha,
    kBeta,
    kCx,
    kCy,
    kCz,
    kCl,
    kCm,
    kCn,
    kCxq,
    kCzq,
    kCmq,
    kCyr,
    kCnr,
    kClp
  };
  static constexpr ColumnSpec kColumns[] = {
      {"alpha_deg", true}, {"beta_deg", true}, {"CX", true},   {"CY", true},   {"CZ", true},
      {"Cl", true},        {"Cm", true},       {"Cn", true},   {"CXq", false}, {"CZq", false},
      {"Cmq", false},      {"CYr", false},     {"Cnr", false}, {"Clp", false},
  };
  const std::vector<Row> rows = ReadCsv(text, path, {kColumns, std::size(kColumns)});
  RequireAlphaInCircle(path, rows, kAlpha);
  for (const Row& r : rows) {
    const double beta_deg = *r.values[kBeta];
    if (beta_deg < -90.0 || beta_deg > 90.0) {
      throw InputError(FormatInputError(
          path, r.line, "beta_deg",
          "must be in [-90, 90] deg (sideslip beta = asin(v / V)), got " + r.texts[kBeta]));
    }
  }

  // The grid: rows grouped by alpha_deg (increasing), each group the first group's beta_deg
  // values in the same, strictly increasing, order.
  const std::string grid_rule =
      "the rows must form a rectangular grid: grouped by alpha_deg in increasing order, each "
      "group listing the same beta_deg values in strictly increasing order";
  std::vector<double> alpha_deg, beta_deg;
  std::vector<std::string> beta_texts;
  const auto axis_text = [&beta_texts] {
    return std::to_string(beta_texts.size()) + " values, " + beta_texts.front() + " to " +
           beta_texts.back();
  };
  const auto group_too_short = [&](const Row& last, const Row& next) {
    return InputError(FormatInputError(
        path, last.line, "beta_deg",
        "non-rectangular grid: the rows of alpha_deg " + last.texts[kAlpha] + " end at beta_deg " +
            last.texts[kBeta] + (next.line > 0 ? "" : " (end of file)") +
            ", but the first group lists beta_deg " + axis_text() + "; " + grid_rule));
  };
  std::size_t group_start = 0, beta_count = 0;  // beta_count: 0 until the first group ends
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    if (i == 0) {
      alpha_deg.push_back(*r.values[kAlpha]);
    } else if (*r.values[kAlpha] < *rows[i - 1].values[kAlpha]) {
      throw InputError(FormatInputError(path, r.line, "alpha_deg",
                                        "must not decrease, got " + r.texts[kAlpha] + " after " +
                                            rows[i - 1].texts[kAlpha] + "; " + grid_rule));
    } else if (*r.values[kAlpha] != *rows[i - 1].values[kAlpha]) {
      if (beta_count == 0) {
        beta_count = i;
      } else if (i - group_start != beta_count) {
        throw group_too_short(rows[i - 1], r);
      }
      group_start = i;
      alpha_deg.push_back(*r.values[kAlpha]);
    }
    const std::size_t j = i - group_start;
    if (beta_count == 0) {
      // The first group sets the beta axis.
      if (j > 0 && !(*r.values[kBeta] > *rows[i - 1].values[kBeta])) {
        throw InputError(FormatInputError(
            path, r.line, "beta_deg",
            "must increase strictly within the rows of alpha_deg " + r.texts[kAlpha] + ", got " +
                r.texts[kBeta] + " after " + rows[i - 1].texts[kBeta] + "; " + grid_rule));
      }
      beta_deg.push_back(*r.values[kBeta]);
      beta_texts.push_back(r.texts[kBeta]);
    } else if (j >= beta_count || *r.values[kBeta] != beta_deg[j]) {
      const std::string expected = j >= beta_count
                                       ? "a new alpha_deg after beta_deg " + beta_texts.back()
                                       : "beta_deg " + beta_texts[j];
      throw InputError(FormatInputError(path, r.line, "beta_deg",
                                        "non-rectangular grid: expected " + expected + ", got " +
                                            r.texts[kBeta] + " (the first group lists beta_deg " +
                                            axis_text() + "); " + grid_rule));
    }
  }
  if (beta_count == 0 || beta_count < 2) {
    throw InputError(FormatInputError(
        path, rows.front().line, "",
        "a 2-D table needs two alpha_deg values or more and two beta_deg values or more, got " +
            std::to_string(alpha_deg.size()) + " and " + std::to_string(beta_deg.size()) + "; " +
            grid_rule));
  }
  if (rows.size() - group_start != beta_count) throw group_too_short(rows.back(), Row{});

  std::vector<physics::CoupledCoefficients> nodes;
  nodes.reserve(rows.size());
  for (const Row& r : rows) {
    const auto v = [&r](std::size_t k) { return r.values[k].value_or(0.0); };
    physics::CoupledCoefficients c;
    c.cx = v(kCx);
    c.cy = v(kCy);
    c.cz = v(kCz);
    c.cl = v(kCl);
    c.cm = v(kCm);
    c.cn = v(kCn);
    c.cxq = v(kCxq);
    c.czq = v(kCzq);
    c.cmq = v(kCmq);
    c.cyr = v(kCyr);
    c.cnr = v(kCnr);
    c.clp = v(kClp);
    nodes.push_back(c);
  }
  return physics::AeroTable2D(std::move(alpha_deg), std::move(beta_deg), std::move(nodes));
}

physics::CanopyAeroTable ParseCanopyAeroTableCsv(const std::string& text, const std::string& path) {
  enum : std::size_t { kAlpha, kCt, kCn, kCm, kCmq };
  static constexpr ColumnSpec kColumns[] = {
      {"alpha_deg", true}, {"CT", true}, {"CN", true}, {"CM", true}, {"CMq", false},
  };
  const std::vector<Row> rows = ReadCsv(text, path, {kColumns, std::size(kColumns)});
  for (const Row& r : rows) {
    const double alpha_deg = *r.values[kAlpha];
    if (alpha_deg < 0.0 || alpha_deg > 180.0) {
      throw InputError(FormatInputError(
          path, r.line, "alpha_deg",
          "must be in [0, 180] deg (total angle of attack acos(u / V), 0 in stable descent), got " +
              r.texts[kAlpha]));
    }
  }
  RequireStrictlyIncreasing(path, rows, kAlpha, "alpha_deg");
  RequireTwoRows(path, rows);

  std::vector<physics::CanopyAeroRow> table;
  table.reserve(rows.size());
  for (const Row& r : rows) {
    const auto v = [&r](std::size_t k) { return r.values[k].value_or(0.0); };
    physics::CanopyAeroRow row;
    row.alpha_deg = v(kAlpha);
    row.c.ct = v(kCt);
    row.c.cn = v(kCn);
    row.c.cm = v(kCm);
    row.c.cmq = v(kCmq);
    table.push_back(row);
  }
  return physics::CanopyAeroTable(std::move(table));
}

std::vector<physics::AtmosphereSample> ParseAtmosphereCsv(const std::string& text,
                                                          const std::string& path) {
  enum : std::size_t { kAltitude, kDensity, kSound, kPressure, kTemperature };
  static constexpr ColumnSpec kColumns[] = {
      {"altitude_m", true},   {"density_kg_m3", true},  {"speed_of_sound_m_s", true},
      {"pressure_Pa", false}, {"temperature_K", false},
  };
  const std::vector<Row> rows = ReadCsv(text, path, {kColumns, std::size(kColumns)});
  RequireStrictlyIncreasing(path, rows, kAltitude, "altitude_m");
  RequirePositive(path, rows, kDensity, "density_kg_m3");
  RequirePositive(path, rows, kSound, "speed_of_sound_m_s");
  RequirePositive(path, rows, kPressure, "pressure_Pa");
  RequirePositive(path, rows, kTemperature, "temperature_K");
  RequireTwoRows(path, rows);

  std::vector<physics::AtmosphereSample> samples;
  samples.reserve(rows.size());
  for (const Row& r : rows) {
    physics::AtmosphereSample s;
    s.altitude_m = *r.values[kAltitude];
    s.density_kg_m3 = *r.values[kDensity];
    s.speed_of_sound_m_s = *r.values[kSound];
    // Optional columns left out: ideal gas, T = a^2 / (gamma R), p = rho R T.
    s.temperature_K = r.values[kTemperature].value_or(s.speed_of_sound_m_s * s.speed_of_sound_m_s /
                                                      (kGamma * kR_J_kgK));
    s.pressure_Pa = r.values[kPressure].value_or(s.density_kg_m3 * kR_J_kgK * s.temperature_K);
    samples.push_back(s);
  }
  return samples;
}

std::vector<physics::WindSample> ParseWindProfileCsv(const std::string& text,
                                                     const std::string& path) {
  enum : std::size_t { kAltitude, kNorth, kEast };
  static constexpr ColumnSpec kColumns[] = {
      {"altitude_m", true}, {"north_m_s", false}, {"east_m_s", false}};
  const std::vector<Row> rows = ReadCsv(text, path, {kColumns, std::size(kColumns)});
  RequireStrictlyIncreasing(path, rows, kAltitude, "altitude_m");
  RequireTwoRows(path, rows);
  std::vector<physics::WindSample> samples;
  samples.reserve(rows.size());
  for (const Row& r : rows) {
    samples.push_back(
        {*r.values[kAltitude], r.values[kNorth].value_or(0.0), r.values[kEast].value_or(0.0)});
  }
  return samples;
}

// Only a regular file of bounded size is read (folders, FIFOs, devices are refused first).
physics::AeroTable LoadAeroTableCsv(const std::string& path) {
  return ParseAeroTableCsv(ReadRegularTextFile(path, kMaxTableFileBytes, "table"), path);
}

physics::AeroTable2D LoadAeroTable2DCsv(const std::string& path) {
  return ParseAeroTable2DCsv(ReadRegularTextFile(path, kMaxTableFileBytes, "table"), path);
}

physics::CanopyAeroTable LoadCanopyAeroTableCsv(const std::string& path) {
  return ParseCanopyAeroTableCsv(ReadRegularTextFile(path, kMaxTableFileBytes, "table"), path);
}

std::vector<physics::AtmosphereSample> LoadAtmosphereCsv(const std::string& path) {
  return ParseAtmosphereCsv(ReadRegularTextFile(path, kMaxTableFileBytes, "table"), path);
}

std::vector<physics::WindSample> LoadWindProfileCsv(const std::string& path) {
  return ParseWindProfileCsv(ReadRegularTextFile(path, kMaxTableFileBytes, "table"), path);
}

}  // namespace parasim::mission
