// A Monte Carlo dispersion campaign (docs/campaign.md): a base mission, a number of runs, a
// master seed and dispersions of mission fields by path. This file holds the campaign's
// definition, its loader, the sampling of one run's inputs and their application to the
// mission's YAML; no simulation (app/campaign_command.h runs them).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

namespace parasim::campaign {

/// kSeed: an integer in [0, 2^31 - 1] from the run's own stream, for a mission's random seed
/// (e.g. the turbulence's, `sm2.turbulence.seed`): each run its own, reproducible.
enum class DistributionKind { kNormal, kUniform, kTriangular, kChoice, kSeed };

/// One dispersed input. Values are absolute (in the field's own unit) unless `relative`: then
/// a normal's sigma and the bounds of the others are fractions of the nominal value, applied as
/// nominal * (1 + x).
struct Dispersion {
  std::string path;  ///< in the mission file, e.g. vehicle.mass.mass_kg (docs/campaign.md)
  DistributionKind kind = DistributionKind::kNormal;
  bool relative = false;
  double sigma = 0;             ///< normal: about the nominal value
  double truncate_sigma = 0;    ///< normal: redrawn beyond +-this many sigma (0: not truncated)
  double min = 0, max = 0;      ///< uniform, triangular: offsets from the nominal value
  double mode = 0;              ///< triangular: offset of the most likely value
  std::vector<double> choices;  ///< choice: the values themselves (never relative)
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
Campaign ParseCampaign(const std::string& text, const std::string& origin,
                       const std::string& base_dir);

/// The sampled offsets of run `index`: one value per dispersion, in the campaign's order (the
/// standard normal deviate times sigma for a normal, the offset for uniform and triangular, the
/// value itself for a choice). Depends on (seed, index) alone.
std::vector<double> SampleRun(const Campaign& campaign, std::uint64_t index);

/// The node a path names in a mission document: map keys separated by dots, list elements by
/// index (`stages[1]`) or, in a list of maps, by their `name` (`parachutes.drogue`,
/// `events.main_snatch`). Throws InputError (naming the campaign file and line) if absent or
/// not a number.
YAML::Node FindNumber(YAML::Node mission, const std::string& path, const std::string& file,
                      int line);

/// The mission document with every dispersion applied (nominal + offset, or nominal * (1 +
/// offset) if relative, or the choice), and the values set, in the campaign's order. A dispersed
/// reefing fraction `...stages[i].fraction` takes its change out of the last stage, so that the
/// fractions still sum to 1 (as `parasim calibrate` does).
YAML::Node ApplyRun(const Campaign& campaign, const YAML::Node& mission,
                    const std::vector<double>& offsets, std::vector<double>* values);

}  // namespace parasim::campaign
