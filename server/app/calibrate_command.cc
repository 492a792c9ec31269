#include "app/calibrate_command.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <regex>

#include "common/error.h"
#include "common/text_file.h"
#include "mission/mission_loader.h"
#include "mission/mission_parameters.h"
#include "sim/simulation.h"

namespace parasim::app {

namespace {

int LineOf(const YAML::Node& node) { return node.Mark().is_null() ? 0 : node.Mark().line + 1; }

[[noreturn]] void Fail(const std::string& file, const YAML::Node& node, const std::string& field,
                       const std::string& what) {
  throw InputError(FormatInputError(file, LineOf(node), field, what));
}

// A key of a map: a name (YAML also allows a list or a map as a key, which no field is).
std::string Key(const std::string& file, const YAML::Node& key, const std::string& parent) {
  if (key.IsScalar()) return key.Scalar();
  const char* got = key.IsMap() ? "a map" : key.IsSequence() ? "a list" : "an empty key";
  Fail(file, key, parent, std::string("keys must be names, got ") + got);
}

double AltitudeAt(const sim::Simulation& simulation, const std::string& event, bool* found) {
  for (const sim::EventRecord& e : simulation.events()) {
    if (e.name == event) {
      *found = true;
      return e.altitude_m;
    }
  }
  *found = false;
  return 0;
}

}  // namespace

CalibrationSpec LoadCalibrationSpec(const std::string& path) {
  // Only a regular file of bounded size is read (a folder, a FIFO or /dev/zero is refused before
  // any byte is read), as a mission file is.
  const std::string yaml_text =
      ReadRegularTextFile(path, kMaxCalibrationFileBytes, "calibration file");
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(FormatInputError(path, e.mark.line + 1, "", e.msg));
  }
  if (!root.IsMap()) Fail(path, root, "", "expected a map with mission, targets");
  CalibrationSpec spec;
  auto number = [&](const YAML::Node& node, const std::string& field) {
    try {
      return node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, node, field, "expected a number");
    }
  };
  auto text = [&](const YAML::Node& node, const std::string& field) {
    if (!node.IsScalar()) Fail(path, node, field, "expected a string");
    return node.as<std::string>();
  };
  for (const auto& item : root) {
    const std::string key = Key(path, item.first, "");
    const YAML::Node& value = item.second;
    if (key == "mission") {
      const std::filesystem::path p(text(value, key));
      spec.mission_path =
          p.is_absolute() ? p.string() : (std::filesystem::path(path).parent_path() / p).string();
    } else if (key == "model") {
      const std::string model = text(value, key);
      if (model == "sm1") {
        spec.model = sim::ModelKind::kSm1;
      } else if (model == "sm2") {
        spec.model = sim::ModelKind::kSm2;
      } else {
        Fail(path, value, key, "unknown model '" + model + "'; allowed: sm1, sm2");
      }
    } else if (key == "tolerance_m") {
      spec.tolerance_m = number(value, key);
      if (!(spec.tolerance_m > 0)) Fail(path, value, key, "must be > 0");
    } else if (key == "max_sweeps") {
      // Checked before the conversion: a double beyond int's range does not convert.
      const double sweeps = number(value, key);
      if (!(sweeps >= 1 && sweeps <= 1000) || sweeps != std::floor(sweeps)) {
        Fail(path, value, key, "must be an integer from 1 to 1000");
      }
      spec.max_sweeps = static_cast<int>(sweeps);
    } else if (key == "targets") {
      if (!value.IsSequence()) Fail(path, value, key, "expected a list");
      for (size_t i = 0; i < value.size(); ++i) {
        const YAML::Node& t = value[i];
        const std::string field = "targets[" + std::to_string(i) + "]";
        if (!t.IsMap()) Fail(path, t, field, "expected a map with event, altitude_m, parameter");
        CalibrationTarget target;
        for (const auto& kv : t) {
          const std::string k = Key(path, kv.first, field);
          if (k == "event") {
            target.event = text(kv.second, field + ".event");
          } else if (k == "altitude_m") {
            target.altitude_m = number(kv.second, field + ".altitude_m");
          } else if (k == "parameter") {
            target.parameter = text(kv.second, field + ".parameter");
          } else {
            Fail(path, kv.first, field + "." + k,
                 "unknown key; allowed: event, altitude_m, parameter");
          }
        }
        if (target.event.empty() || target.parameter.empty()) {
          Fail(path, t, field, "needs event, altitude_m and parameter");
        }
        spec.targets.push_back(target);
      }
    } else {
      Fail(path, item.first, key,
           "unknown key; allowed: mission, model, tolerance_m, max_sweeps, targets");
    }
  }
  if (spec.mission_path.empty())
    Fail(path, root, "mission", "missing (the mission file to calibrate)");
  if (spec.targets.empty()) Fail(path, root, "targets", "missing or empty");
  return spec;
}

StatusOr<CalibrationResult> Calibrate(const CalibrationSpec& spec, mission::Mission mission) {
  CalibrationResult result;
  sim::SimulationOptions options;
  options.model = spec.model;
  if (spec.model == sim::ModelKind::kSm2) {
    // From SM2's own values; the block emptied, so that it does not undo the parameters varied.
    StatusOr<mission::Mission> sm2 = mission::WithSm2Calibration(std::move(mission));
    if (!sm2.ok()) return sm2.status();
    mission = std::move(sm2).value();
  }
  for (const CalibrationTarget& t : spec.targets) {
    StatusOr<double> v = GetParameter(mission, t.parameter);
    if (!v.ok()) return v.status();
    result.initial_values.push_back(*v);
  }
  // One run to the last target event; returns each target event's altitude.
  auto run = [&](const mission::Mission& m) -> StatusOr<std::vector<double>> {
    ++result.runs;
    sim::Simulation simulation(std::make_shared<const mission::Mission>(m), options);
    if (Status s = simulation.Initialize(); !s.ok()) return s;
    std::vector<double> altitudes(spec.targets.size(), 0.0);
    std::vector<bool> seen(spec.targets.size(), false);
    size_t found = 0;
    while (found < spec.targets.size()) {
      StatusOr<bool> more = simulation.Advance();
      if (!more.ok()) return more.status();
      found = 0;
      for (size_t i = 0; i < spec.targets.size(); ++i) {
        bool hit = false;
        altitudes[i] = AltitudeAt(simulation, spec.targets[i].event, &hit);
        seen[i] = hit;
        found += hit ? 1 : 0;
      }
      if (!*more) break;
    }
    for (size_t i = 0; i < spec.targets.size(); ++i) {
      if (!seen[i]) return NotFoundError("event '" + spec.targets[i].event + "' never fired");
    }
    return altitudes;
  };

  StatusOr<std::vector<double>> altitudes = run(mission);
  if (!altitudes.ok()) return altitudes.status();
  for (result.sweeps = 1; result.sweeps <= spec.max_sweeps; ++result.sweeps) {
    for (size_t i = 0; i < spec.targets.size(); ++i) {
      const CalibrationTarget& target = spec.targets[i];
      // Secant iteration on this target's parameter, the others held.
      double x0 = *GetParameter(mission, target.parameter);
      double f0 = (*altitudes)[i] - target.altitude_m;
      if (std::abs(f0) < spec.tolerance_m / 4) continue;
      // The largest value the parameter may take (a stage fraction must leave some of the
      // last stage's fraction).
      double upper = 1e300;
      if (target.parameter.find(".stages[") != std::string::npos) {
        double others = 0;
        for (const mission::Parachute& p : mission.parachutes) {
          if (target.parameter.rfind("parachutes." + p.name + ".stages[", 0) == 0) {
            for (size_t k = 0; k + 1 < p.stages.size(); ++k) others += p.stages[k].fraction;
          }
        }
        upper = x0 + 0.95 * (1 - others);
      }
      double x1 = std::min(x0 * 1.01, (x0 + upper) / 2);
      for (int iteration = 0; iteration < 30; ++iteration) {
        if (Status s = SetParameter(&mission, target.parameter, x1); !s.ok()) return s;
        altitudes = run(mission);
        if (!altitudes.ok()) return altitudes.status();
        const double f1 = (*altitudes)[i] - target.altitude_m;
        if (std::abs(f1) < spec.tolerance_m / 4 || f1 == f0) break;
        const double x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        x0 = x1;
        f0 = f1;
        // Keep a step within a factor of two: the response is monotonic but not linear.
        x1 = std::clamp(x2, x1 / 2, std::min(x1 * 2, upper));
      }
    }
    bool all = true;
    for (size_t i = 0; i < spec.targets.size(); ++i) {
      all = all && std::abs((*altitudes)[i] - spec.targets[i].altitude_m) < spec.tolerance_m;
    }
    if (all) {
      result.converged = true;
      break;
    }
  }
  result.sweeps = std::min(result.sweeps, spec.max_sweeps);
  for (const CalibrationTarget& t : spec.targets)
    result.values.push_back(*GetParameter(mission, t.parameter));
  result.altitudes_m = *altitudes;
  return result;
}

int RunCalibrate(const std::string& path, std::ostream& out, std::ostream& err) {
  CalibrationSpec spec;
  mission::Mission mission;
  try {
    spec = LoadCalibrationSpec(path);
    mission = mission::LoadMission(spec.mission_path);
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
  for (const CalibrationTarget& t : spec.targets) {
    if (StatusOr<double> v = GetParameter(mission, t.parameter); !v.ok()) {
      err << "error: " << path << ": " << v.status().message() << "\n";
      return 2;
    }
  }
  StatusOr<CalibrationResult> result = Calibrate(spec, mission);
  if (!result.ok()) {
    err << "error: calibration run failed: " << result.status().message() << "\n";
    return 1;
  }
  char line[256];
  out << "Calibration of " << spec.mission_path << " with " << sim::ModelName(spec.model) << " ("
      << result->runs << " runs, " << result->sweeps << " sweeps)\n\n";
  std::snprintf(line, sizeof line, "  %-20s %12s %12s %8s   %-40s %12s %12s\n", "event", "target m",
                "simulated m", "error %", "parameter", "was", "calibrated");
  out << line;
  for (size_t i = 0; i < spec.targets.size(); ++i) {
    const CalibrationTarget& t = spec.targets[i];
    std::snprintf(line, sizeof line, "  %-20s %12.1f %12.1f %8.3f   %-40s %12.6g %12.6g\n",
                  t.event.c_str(), t.altitude_m, result->altitudes_m[i],
                  100 * (result->altitudes_m[i] - t.altitude_m) / t.altitude_m, t.parameter.c_str(),
                  result->initial_values[i], result->values[i]);
    out << line;
  }
  if (!result->converged) {
    err << "error: not within " << spec.tolerance_m << " m after " << spec.max_sweeps
        << " sweeps\n";
    return 1;
  }
  out << "\nAll targets within " << spec.tolerance_m << " m. Put the calibrated values into "
      << (spec.model == sim::ModelKind::kSm2 ? "the mission's sm2.calibration map"
                                             : "the mission file")
      << ".\n";
  return 0;
}

}  // namespace parasim::app
