// A Monte Carlo dispersion campaign (docs/campaign.md): a base mission, a number of runs, a
// master seed and dispersions of mission fields by path. This file holds the campaign's
// definition, its loader, the sampling of one run's inputs and their application to the
// mission's YAML; no simulation (campaign_run.h runs one, for `parasim campaign` and the server).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "mission/mission_loader.h"
#include "physics/wind.h"

namespace parasim::campaign {

/// kSeed: an integer in [0, 2^31 - 1] from the run's own stream, for a mission's random seed
/// (e.g. the turbulence's, `sm2.turbulence.seed`): each run its own, reproducible.
enum class DistributionKind { kNormal, kUniform, kTriangular, kChoice, kSeed };

/// What a dispersion changes: a field of the mission (by path), or the mission's steady wind
/// profile as a whole (the paths `wind.scale`, `wind.rotation_deg`, `wind.profile`; the mission
/// itself has no top-level `wind`, so these cannot name a field).
enum class Target { kField, kWindScale, kWindRotation, kWindProfile };

/// One dispersed input. Values are absolute (in the field's own unit) unless `relative`: then
/// a normal's sigma and the bounds of the others are fractions of the nominal value, applied as
/// nominal * (1 + x).
struct Dispersion {
  std::string path;  ///< in the mission file, e.g. vehicle.mass.mass_kg (docs/campaign.md)
  Target target = Target::kField;
  DistributionKind kind = DistributionKind::kNormal;
  bool relative = false;
  double sigma = 0;             ///< normal: about the nominal value
  double truncate_sigma = 0;    ///< normal: redrawn beyond +-this many sigma (0: not truncated)
  double min = 0, max = 0;      ///< uniform, triangular: offsets from the nominal value
  double mode = 0;              ///< triangular: offset of the most likely value
  std::vector<double> choices;  ///< choice: the values themselves (never relative)
  /// choice of names, for a text field (e.g. sm2.turbulence.exceedance): the run's value is the
  /// index of the name picked.
  std::vector<std::string> names;
  /// choice of wind profile files (wind.profile), resolved against the campaign file's folder,
  /// and their rows, read once at load: the run's value is the index of the file picked.
  std::vector<std::string> files;
  std::vector<std::vector<physics::WindSample>> profiles;
  std::vector<double> weights;  ///< choice: relative weights (all equal if empty)
  int line = 0;                 ///< in the campaign file, for messages
};

/// Two normal dispersions drawn with correlation rho (e.g. mass and CG).
struct Correlation {
  std::string first, second;
  double rho = 0;
};

struct Campaign {
  std::string file;          ///< the campaign file, for messages
  std::string mission_path;  ///< resolved against the campaign file's folder
  int runs = 0;
  std::uint64_t seed = 0;
  std::string model = "sm1";
  std::vector<Dispersion> dispersions;
  std::vector<Correlation> correlations;
};

/// Reads and checks a campaign file; throws InputError naming the file, line, field and what
/// is allowed. Only a regular file of bounded size is read.
Campaign LoadCampaign(const std::string& path);
/// The same from text (`origin` names it in messages, `base_dir` resolves the mission path).
/// With `access` restricted (a client's text in a server), the base mission and the wind
/// profile files must lie under its folders (mission::ResolveAllowedPath), else InputError
/// naming the line and field.
Campaign ParseCampaign(const std::string& text, const std::string& origin,
                       const std::string& base_dir, const mission::FileAccess& access = {});

/// The sampled offsets of run `index`: one value per dispersion, in the campaign's order (the
/// standard normal deviate times sigma for a normal, the offset for uniform and triangular, the
/// value itself for a choice of values, the index picked for a choice of names or files).
/// Depends on (seed, index) alone.
std::vector<double> SampleRun(const Campaign& campaign, std::uint64_t index);

/// The node a path names in a mission document: map keys separated by dots, list elements by
/// index (`stages[1]`) or, in a list of maps, by their `name` (`parachutes.drogue`,
/// `events.main_snatch`). Throws InputError (naming the campaign file and line) if absent or
/// not a number.
YAML::Node FindNumber(YAML::Node mission, const std::string& path, const std::string& file,
                      int line);

/// Checks every dispersion against the base mission before any run: a field path names a number
/// of it (a text field, for a choice of names); `wind.scale` and `wind.rotation_deg` need a wind
/// profile (the mission's `environment.wind` or a `wind.profile` set). Throws InputError naming
/// the campaign file and line.
void CheckAgainstMission(const Campaign& campaign, const YAML::Node& mission);

/// The mission document with every dispersion applied (nominal + offset, or nominal * (1 +
/// offset) if relative, or the choice), and the values set, in the campaign's order. A dispersed
/// reefing fraction `...stages[i].fraction` takes its change out of the last stage, so that the
/// fractions still sum to 1 (as `parasim calibrate` does). The wind: first the profile picked
/// (`wind.profile`) replaces `environment.wind`, then `wind.scale` (nominal 1) multiplies every
/// row's north and east components and `wind.rotation_deg` (nominal 0) turns them about the
/// vertical, from north towards east (the two commute). A draw the mission cannot take (a
/// negative scale, a fraction leaving the last stage <= 0) throws InputError: that run fails.
YAML::Node ApplyRun(const Campaign& campaign, const YAML::Node& mission,
                    const std::vector<double>& offsets, std::vector<double>* values);

}  // namespace parasim::campaign
