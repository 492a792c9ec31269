#include "campaign/campaign_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "campaign/random.h"
#include "common/error.h"
#include "common/number_format.h"
#include "common/text_file.h"
#include "sim/simulation.h"

namespace parasim::campaign {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Shortest(double v) {
  char text[kShortestDoubleRoom];
  return std::string(text, FormatShortest(text, v));
}

std::string Cell(double v) { return std::isfinite(v) ? Shortest(v) : ""; }

std::string Quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

}  // namespace

OutcomeColumns ColumnsOf(const mission::Mission& m) {
  OutcomeColumns c;
  c.names = {"ground_time_s",          "ground_north_m",       "ground_east_m",
             "touchdown_airspeed_m_s", "touchdown_v_down_m_s", "peak_load_factor_g"};
  for (const mission::Parachute& p : m.parachutes) {
    c.parachutes.push_back(p.name);
    c.names.push_back(p.name + ".peak_riser_force_N");
    c.names.push_back(p.name + ".peak_canopy_force_N");
  }
  for (const mission::Event& e : m.events) {
    c.events.push_back(e.name);
    c.names.push_back(e.name + ".time_s");
    c.names.push_back(e.name + ".altitude_m");
  }
  return c;
}

PreparedCampaign PrepareCampaign(Campaign campaign, const std::string& model,
                                 const mission::FileAccess& access) {
  PreparedCampaign p;
  p.campaign = std::move(campaign);
  if (!model.empty()) p.campaign.model = model;
  const StatusOr<sim::ModelKind> parsed = sim::ParseModelName(p.campaign.model);
  if (!parsed.ok()) throw InputError(parsed.status().message());
  p.model = *parsed;
  p.access = access;
  // The base mission: loaded once to check it and learn its columns, kept as YAML to disperse.
  p.mission_text =
      ReadRegularTextFile(p.campaign.mission_path, kMaxMissionFileBytes, "mission file");
  p.mission_dir = std::filesystem::path(p.campaign.mission_path).parent_path().string();
  const mission::Mission nominal = mission::LoadMissionFromString(
      p.mission_text, p.campaign.mission_path, p.mission_dir, access);
  p.columns = ColumnsOf(nominal);
  p.mission_name = nominal.name;
  try {
    p.mission = YAML::Load(p.mission_text);
  } catch (const YAML::Exception& e) {
    throw InputError(p.campaign.mission_path + ": " + e.what());
  }
  // Every path must name a number of the base mission (a clear error now, not in every run).
  CheckAgainstMission(p.campaign, p.mission);
  return p;
}

CampaignRun::CampaignRun(const PreparedCampaign& prepared, long index,
                         std::function<void(const sim::Sample&)> on_sample)
    : prepared_(prepared), on_sample_(std::move(on_sample)) {
  const Campaign& campaign = prepared.campaign;
  outcome_.run = index;
  outcome_.outcomes.assign(prepared.columns.names.size(), kNaN);
  outcome_.inputs.assign(campaign.dispersions.size(), kNaN);
  try {
    const std::vector<double> offsets = SampleRun(campaign, static_cast<std::uint64_t>(index));
    const YAML::Node doc = ApplyRun(campaign, prepared.mission, offsets, &outcome_.inputs);
    // Loaded from the document itself: emitting and parsing it again cost a campaign's run more
    // than all the rest of its machinery (bench/README.md, "Campaigns").
    std::string identity =
        prepared.mission_text + "\n# campaign run " + std::to_string(index) + ":";
    for (double v : outcome_.inputs) identity += " " + Shortest(v);
    const auto mission = std::make_shared<const mission::Mission>(mission::LoadMissionFromNode(
        doc, identity, campaign.mission_path + " (campaign run " + std::to_string(index) + ")",
        prepared.mission_dir, prepared.access));
    sim::SimulationOptions options;
    options.model = prepared.model;
    simulation_ = std::make_unique<sim::Simulation>(mission, options);
  } catch (const std::exception& e) {
    Fail(e.what());
  }
}

CampaignRun::~CampaignRun() = default;

double CampaignRun::sim_time_s() const {
  return simulation_ && initialized_ ? simulation_->current().time_s : 0.0;
}

bool CampaignRun::Continue(std::chrono::steady_clock::time_point deadline) {
  if (done_) return true;
  try {
    // What sim::Simulation::Run does, in pieces: the same calls in the same order.
    if (!initialized_) {
      initialized_ = true;
      if (Status s = simulation_->Initialize(); !s.ok()) {
        Finish(s);
        return true;
      }
      if (on_sample_) on_sample_(simulation_->current());
    }
    do {
      StatusOr<bool> more = simulation_->Advance();
      if (!more.ok()) {
        Finish(more.status());
        return true;
      }
      if (!*more) {
        Finish(OkStatus());
        return true;
      }
      if (on_sample_) on_sample_(simulation_->current());
    } while (std::chrono::steady_clock::now() < deadline);
  } catch (const std::exception& e) {
    Fail(e.what());
    return true;
  }
  return false;
}

void CampaignRun::Fail(const std::string& why) {
  outcome_.outcomes.assign(prepared_.columns.names.size(), kNaN);
  outcome_.status = "failed: " + why;
  std::replace(outcome_.status.begin(), outcome_.status.end(), '\n', ' ');
  done_ = true;
  simulation_.reset();
}

void CampaignRun::Finish(const Status& status) {
  const OutcomeColumns& columns = prepared_.columns;
  const sim::Simulation& simulation = *simulation_;
  const sim::Sample& end = simulation.current();
  const bool ground = simulation.finish_reason().find("ground") != std::string::npos;
  std::vector<double>& out = outcome_.outcomes;
  std::size_t k = 0;
  out[k++] = ground ? end.time_s : kNaN;
  out[k++] = ground ? end.north_m : kNaN;
  out[k++] = ground ? end.east_m : kNaN;
  out[k++] = ground ? end.airspeed_m_s : kNaN;
  out[k++] = ground ? end.v_down_m_s : kNaN;
  const sim::Peaks& peaks = simulation.peaks();
  out[k++] = peaks.load_factor_g.value;
  for (std::size_t p = 0; p < columns.parachutes.size(); ++p) {
    out[k++] = peaks.riser_force_N[p].value;
    out[k++] = peaks.canopy_force_N[p].value;
  }
  for (const std::string& name : columns.events) {
    double t = kNaN, h = kNaN;
    for (const sim::EventRecord& e : simulation.events()) {
      if (e.kind == sim::EventKind::kTimeline && e.name == name) {
        t = e.time_s;
        h = e.altitude_m;
        break;
      }
    }
    out[k++] = t;
    out[k++] = h;
  }
  outcome_.anomalies = static_cast<int>(simulation.anomalies().size());
  if (!status.ok()) {
    outcome_.status = "failed: " + status.ToString();
  } else if (!ground) {
    outcome_.status = "failed: did not reach the ground (" + simulation.finish_reason() + ")";
  } else if (outcome_.anomalies > 0) {
    outcome_.status = "anomaly: " + simulation.anomalies().front();
  }
  // One line, as runs.csv writes it (a row read back from the journal is the same).
  std::replace(outcome_.status.begin(), outcome_.status.end(), '\n', ' ');
  done_ = true;
  simulation_.reset();  // its memory goes now, not when the next run replaces this one
}

std::string HeaderOf(const Campaign& campaign, const OutcomeColumns& columns) {
  std::string header = "run,seed,status,anomalies";
  for (const Dispersion& d : campaign.dispersions) header += "," + d.path;
  for (const std::string& name : columns.names) header += "," + name;
  return header;
}

std::string SeedText(const Campaign& campaign, long run) {
  char seed[24];
  std::snprintf(
      seed, sizeof seed, "%016llx",
      static_cast<unsigned long long>(RunSeed(campaign.seed, static_cast<std::uint64_t>(run))));
  return seed;
}

std::string RowOf(const Campaign& campaign, const RunOutcome& r) {
  std::string row = std::to_string(r.run) + "," + SeedText(campaign, r.run) + "," +
                    Quoted(r.status) + "," + std::to_string(r.anomalies);
  for (double v : r.inputs) row += "," + Cell(v);
  for (double v : r.outcomes) row += "," + Cell(v);
  return row + "\n";
}

}  // namespace parasim::campaign
