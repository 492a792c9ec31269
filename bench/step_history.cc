// The integrator's step-size history on the reference mission (config/missions/ard.yaml), for
// SM1 or SM2: IDA's step size and order along the descent, and which state components set them
// (the largest weighted terms of IDA's local error estimate), phase by phase (bench/README.md,
// "Where the steps go").
//
//   parasim_step_history [--model sm1|sm2] [--mission FILE] [--csv FILE] [--bands N]
//                        [--modes T1,T2,...]
//
// --mission runs another mission than the ARD one. --csv writes one row per internal step: t,
// h, order, phase, the component whose weighted local error was largest and its share of the
// error norm's sum of squares, and the second largest. The summary table splits the longest
// phase (the descent under the mains) into N bands of equal duration (default 4). --modes
// linearises the model at the first step after each time given (central differences of the
// residual in y and y') and prints the oscillatory modes of M y' = f(y): frequency, damping
// ratio and the components that carry them.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "bench_cli.h"
#include "common/error.h"
#include "mission/mission.h"
#include "mission/mission_loader.h"
#include "physics/sm1.h"
#include "physics/sm2_state.h"
#include "sim/simulation.h"
#include "solver/ida_integrator.h"

#ifndef PARASIM_SOURCE_DIR
#error "PARASIM_SOURCE_DIR must name the source tree (see bench/CMakeLists.txt)"
#endif

namespace {

namespace mission = parasim::mission;
namespace physics = parasim::physics;
namespace sim = parasim::sim;
namespace solver = parasim::solver;

std::vector<std::string> ComponentNames(sim::ModelKind model, const mission::Mission& m) {
  std::vector<std::string> names = {"u",  "v",  "w",  "p",     "q",    "r",    "e0",
                                    "e1", "e2", "e3", "north", "east", "down", "path"};
  for (const mission::Parachute& p : m.parachutes) {
    if (model == sim::ModelKind::kSm1) {
      // Sm1StateLayout: separation, speed, then the riser's direction (3).
      for (const char* c : {"separation", "speed", "riser_n", "riser_e", "riser_d"}) {
        names.push_back(p.name + "." + c);
      }
      continue;
    }
    for (const char* c : {"x_c", "y_c", "z_c", "u_c", "v_c", "w_c", "e0_c", "e1_c", "e2_c", "e3_c",
                          "p_c", "q_c", "r_c", "x_j", "y_j", "z_j"}) {
      names.push_back(p.name + "." + c);
    }
  }
  return names;
}

// The phase a step belongs to, from the parachutes' states during it.
std::string PhaseOf(const physics::Sm1Mode& mode, const mission::Mission& m) {
  std::string inflating, open;
  for (size_t i = 0; i < mode.parachutes.size(); ++i) {
    const physics::ParachuteMode& p = mode.parachutes[i];
    if (p.status == physics::CanopyStatus::kInflating) inflating = m.parachutes[i].name;
    if (p.status == physics::CanopyStatus::kOpen) open = m.parachutes[i].name;
  }
  if (!inflating.empty()) return inflating + " inflating";
  if (!open.empty()) return open + " open";
  return "no parachute";
}

struct PhaseFigures {
  std::string name;
  double t_first = 0, t_last = 0;
  double altitude_first = 0, altitude_last = 0;
  std::vector<double> h;
  std::map<int, long> orders;
  long error_test_failures = 0, newton_failures = 0;
  std::vector<long> dominant;  // per component: steps whose largest weighted error it had
  std::vector<double> share;   // per component: sum over steps of its share of the norm^2
};

// The modes of the model linearised at (t, y, y'): F(y + dy, y' + dy') = J_y dy + J_yp dy', so
// solutions dy = v exp(lambda t) have J_y v + lambda J_yp v = 0.
void PrintModes(sim::DescentModel& model, double t, const std::vector<double>& y,
                const std::vector<double>& yp, const physics::Sm1Mode& mode,
                const std::vector<std::string>& names) {
  const int n = static_cast<int>(y.size());
  Eigen::MatrixXd J_y(n, n), J_yp(n, n);
  std::vector<double> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<double> yy = y, pp = yp;
      std::vector<double>& v = pass == 0 ? yy : pp;
      const double delta = 1e-6 * std::max(1.0, std::abs(v[static_cast<size_t>(j)]));
      v[static_cast<size_t>(j)] += delta;
      model.Residual(t, yy.data(), pp.data(), mode, a.data());
      v[static_cast<size_t>(j)] -= 2 * delta;
      model.Residual(t, yy.data(), pp.data(), mode, b.data());
      Eigen::MatrixXd& J = pass == 0 ? J_y : J_yp;
      for (int i = 0; i < n; ++i) {
        J(i, j) = (a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]) / (2 * delta);
      }
    }
  }
  // Frozen blocks (rows y'_i, columns untouched) have J_yp's identity there: eigenvalue 0.
  const Eigen::MatrixXd A = -J_yp.fullPivLu().solve(J_y);
  Eigen::EigenSolver<Eigen::MatrixXd> solver(A);
  std::printf("  modes at t = %.2f s (altitude %.0f m), oscillatory ones (Im > 0):\n", t,
              -y[physics::Sm1StateLayout::kDown]);
  for (int k = 0; k < n; ++k) {
    const std::complex<double> lambda = solver.eigenvalues()[k];
    if (lambda.imag() <= 1e-3) continue;
    const Eigen::VectorXcd v = solver.eigenvectors().col(k);
    // The components that carry the mode, by the share of |v_i| scaled by the weight a unit of
    // that component has in IDA's error test (1 / (rtol |y_i| + atol) with 1e-7 both).
    std::vector<std::pair<double, int>> parts;
    double total = 0;
    for (int i = 0; i < n; ++i) {
      const double w = 1.0 / (1e-7 * std::abs(y[static_cast<size_t>(i)]) + 1e-7);
      const double x = std::abs(v[i]) * w;
      parts.emplace_back(x * x, i);
      total += x * x;
    }
    std::sort(parts.rbegin(), parts.rend());
    std::ostringstream carried;
    for (int m = 0; m < 3; ++m) {
      carried << (m ? ", " : "") << names[static_cast<size_t>(parts[static_cast<size_t>(m)].second)]
              << " "
              << static_cast<int>(std::lround(100 * parts[static_cast<size_t>(m)].first / total))
              << "%";
    }
    std::printf("    %8.3f Hz  zeta %9.2e  (lambda %10.4f %+10.4f i)  %s\n",
                lambda.imag() / (2 * M_PI), -lambda.real() / std::abs(lambda), lambda.real(),
                lambda.imag(), carried.str().c_str());
  }
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_name = "sm1", csv_path, mission_path;
  int bands = 4;
  std::vector<double> mode_times;
  CLI::App app{
      "IDA's step sizes and orders along a descent (the ARD mission by default) and the state\n"
      "components that set them, phase by phase (bench/README.md, \"Where the steps go\")."};
  app.add_option("--model", model_name, "The model")
      ->capture_default_str()
      ->check(CLI::IsMember({"sm1", "sm2"}));
  app.add_option("--mission", mission_path, "Another mission file than the ARD one")
      ->check(CLI::ExistingFile);
  app.add_option("--csv", csv_path, "Write one row per internal step to this file");
  app.add_option("--bands", bands, "Bands of equal duration the longest phase is split into")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--modes", mode_times,
                 "Linearise the model at the first step after each of these times (s) and print "
                 "its oscillatory modes")
      ->delimiter(',')
      ->check(parasim::cli::kNonNegative);
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  std::sort(mode_times.begin(), mode_times.end());
  const sim::ModelKind model = *sim::ParseModelName(model_name);  // one of IsMember's names
  // Opened before the run, so that a folder that is not there is said at once, not after it.
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) {
      std::fprintf(stderr, "--csv %s: cannot be written: %s\n", csv_path.c_str(),
                   std::strerror(errno));
      return 2;
    }
  }
  std::shared_ptr<const mission::Mission> ard;
  try {
    ard = std::make_shared<const mission::Mission>(mission::LoadMission(
        mission_path.empty() ? std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"
                             : mission_path));
  } catch (const parasim::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  const std::vector<std::string> names = ComponentNames(model, *ard);
  const size_t n = names.size();

  struct Step {
    double t, h, altitude;
    int order;
    std::string phase;
    int dominant;
    double dominant_share;
    std::vector<double> share;
    long error_test_failures, newton_failures;
  };
  std::vector<Step> steps;
  solver::StepDiagnostics d;
  long last_etf = 0, last_ncf = 0;
  sim::SimulationOptions options;
  options.model = model;
  options.output_interval_s = 0.01;
  const sim::Simulation* running = nullptr;
  std::unique_ptr<sim::DescentModel> linearised;  // a copy of the model, for --modes
  size_t next_mode = 0;
  std::vector<std::string> mode_reports;
  options.step_observer = [&](const solver::IdaIntegrator& integrator,
                              const physics::Sm1Mode& mode) {
    if (next_mode < mode_times.size() && integrator.t() >= mode_times[next_mode]) {
      ++next_mode;
      if (!linearised) {
        auto made = sim::MakeDescentModel(model, running->mission());
        if (made.ok()) linearised = std::move(made).value();
      }
      if (linearised && static_cast<size_t>(linearised->size()) != names.size()) {
        std::fprintf(stderr,
                     "component names (%zu) do not match the state (%d): fix ComponentNames\n",
                     names.size(), linearised->size());
        std::exit(1);
      }
      if (linearised) {
        const std::vector<double> y(integrator.y(), integrator.y() + integrator.size());
        const std::vector<double> yp(integrator.yp(), integrator.yp() + integrator.size());
        PrintModes(*linearised, integrator.t(), y, yp, mode, names);
      }
    }
    integrator.LastStep(&d);
    const solver::IdaStats stats = integrator.stats();
    Step s;
    s.t = d.t_s;
    s.h = d.h_s;
    s.order = d.order;
    s.altitude = -integrator.y()[physics::Sm1StateLayout::kDown];  // at the delivered time
    s.phase = PhaseOf(mode, *ard);
    s.share.assign(n, 0.0);
    double sum = 0;
    for (size_t i = 0; i < n && i < d.tested.size(); ++i) {
      if (!d.tested[i]) continue;
      const double x = d.error_weights[i] * d.local_errors[i];
      s.share[i] = x * x;
      sum += x * x;
    }
    s.dominant = -1;
    s.dominant_share = 0;
    for (size_t i = 0; i < n; ++i) {
      if (sum > 0) s.share[i] /= sum;
      if (s.share[i] > s.dominant_share) {
        s.dominant_share = s.share[i];
        s.dominant = static_cast<int>(i);
      }
    }
    s.error_test_failures = stats.error_test_failures - last_etf;
    s.newton_failures = stats.nonlinear_failures - last_ncf;
    last_etf = stats.error_test_failures;
    last_ncf = stats.nonlinear_failures;
    steps.push_back(std::move(s));
  };
  sim::Simulation simulation(ard, options);
  running = &simulation;
  if (const parasim::Status st = simulation.Run(nullptr); !st.ok()) {
    std::fprintf(stderr, "run failed: %s\n", st.ToString().c_str());
    return 1;
  }
  const solver::IdaStats total = simulation.solver_stats();
  std::printf("%s, %s: %.2f simulated s, %ld steps, %ld error-test and %ld Newton failures\n",
              ard->name.c_str(), sim::ModelName(model), simulation.current().time_s, total.steps,
              total.error_test_failures, total.nonlinear_failures);

  if (!csv_path.empty()) {
    csv << "t_s,h_s,order,altitude_m,phase,dominant,dominant_share,second,second_share\n";
    for (const Step& s : steps) {
      int second = -1;
      double second_share = 0;
      for (size_t i = 0; i < n; ++i) {
        if (static_cast<int>(i) != s.dominant && s.share[i] > second_share) {
          second_share = s.share[i];
          second = static_cast<int>(i);
        }
      }
      char line[512];
      std::snprintf(line, sizeof line, "%.9g,%.6g,%d,%.3f,%s,%s,%.3f,%s,%.3f\n", s.t, s.h, s.order,
                    s.altitude, s.phase.c_str(),
                    s.dominant >= 0 ? names[static_cast<size_t>(s.dominant)].c_str() : "",
                    s.dominant_share, second >= 0 ? names[static_cast<size_t>(second)].c_str() : "",
                    second_share);
      csv << line;
    }
    csv.close();
    if (!csv) {
      std::fprintf(stderr, "--csv %s: writing failed\n", csv_path.c_str());
      return 1;
    }
  }

  // Phases in the order met; the last open parachute's phase split into altitude bands.
  std::vector<PhaseFigures> phases;
  std::string last_phase;
  for (const Step& s : steps) {
    if (phases.empty() || s.phase != last_phase) {
      PhaseFigures p;
      p.name = s.phase;
      p.t_first = s.t - s.h;
      p.altitude_first = s.altitude;
      p.dominant.assign(n, 0);
      p.share.assign(n, 0.0);
      phases.push_back(std::move(p));
      last_phase = s.phase;
    }
    PhaseFigures& p = phases.back();
    p.t_last = s.t;
    p.altitude_last = s.altitude;
    p.h.push_back(s.h);
    ++p.orders[s.order];
    p.error_test_failures += s.error_test_failures;
    p.newton_failures += s.newton_failures;
    if (s.dominant >= 0) ++p.dominant[static_cast<size_t>(s.dominant)];
    for (size_t i = 0; i < n; ++i) p.share[i] += s.share[i];
  }
  // Split the longest phase (the descent under the mains) into bands of equal duration.
  auto longest = std::max_element(phases.begin(), phases.end(), [](const auto& a, const auto& b) {
    return a.t_last - a.t_first < b.t_last - b.t_first;
  });
  if (bands > 1 && longest != phases.end()) {
    const PhaseFigures whole = *longest;
    const size_t at = static_cast<size_t>(longest - phases.begin());
    std::vector<PhaseFigures> split(static_cast<size_t>(bands));
    const double span = (whole.t_last - whole.t_first) / bands;
    for (int b = 0; b < bands; ++b) {
      PhaseFigures& p = split[static_cast<size_t>(b)];
      p.name = whole.name + " " + std::to_string(b + 1) + "/" + std::to_string(bands);
      p.t_first = whole.t_first + b * span;
      p.t_last = p.t_first + span;
      p.dominant.assign(n, 0);
      p.share.assign(n, 0.0);
      p.altitude_first = -1;
    }
    for (const Step& s : steps) {
      if (s.phase != whole.name) continue;
      const int b = std::clamp(static_cast<int>((s.t - whole.t_first) / span), 0, bands - 1);
      PhaseFigures& p = split[static_cast<size_t>(b)];
      if (p.altitude_first < 0) p.altitude_first = s.altitude;
      p.altitude_last = s.altitude;
      p.h.push_back(s.h);
      ++p.orders[s.order];
      p.error_test_failures += s.error_test_failures;
      p.newton_failures += s.newton_failures;
      if (s.dominant >= 0) ++p.dominant[static_cast<size_t>(s.dominant)];
      for (size_t i = 0; i < n; ++i) p.share[i] += s.share[i];
    }
    phases.erase(phases.begin() + static_cast<long>(at));
    phases.insert(phases.begin() + static_cast<long>(at), split.begin(), split.end());
  }

  std::printf("\n%-22s %15s %13s %7s %8s %9s %9s %9s %6s %9s  %s\n", "phase", "t (s)",
              "altitude (m)", "steps", "steps/s", "h p10", "h median", "h p90", "order", "etf/ncf",
              "largest weighted local error: share of steps (mean share of the norm^2)");
  for (const PhaseFigures& p : phases) {
    if (p.h.empty()) continue;
    const double duration = p.t_last - p.t_first;
    double order_mean = 0;
    long count = 0;
    for (const auto& [k, c] : p.orders) {
      order_mean += static_cast<double>(k * c);
      count += c;
    }
    order_mean /= static_cast<double>(std::max(count, 1L));
    std::vector<size_t> by(n);
    for (size_t i = 0; i < n; ++i) by[i] = i;
    std::sort(by.begin(), by.end(),
              [&](size_t a, size_t b) { return p.dominant[a] > p.dominant[b]; });
    std::string top;
    for (size_t k = 0; k < 4 && k < n && p.dominant[by[k]] > 0; ++k) {
      char part[96];
      std::snprintf(
          part, sizeof part, "%s%s %.0f%% (%.0f%%)", k ? ", " : "", names[by[k]].c_str(),
          100.0 * static_cast<double>(p.dominant[by[k]]) / static_cast<double>(p.h.size()),
          100.0 * p.share[by[k]] / static_cast<double>(p.h.size()));
      top += part;
    }
    char t_range[32], alt_range[32], fails[32];
    std::snprintf(t_range, sizeof t_range, "%.2f-%.2f", p.t_first, p.t_last);
    std::snprintf(alt_range, sizeof alt_range, "%.0f-%.0f", p.altitude_first, p.altitude_last);
    std::snprintf(fails, sizeof fails, "%ld/%ld", p.error_test_failures, p.newton_failures);
    std::printf("%-22s %15s %13s %7zu %8.1f %9.3g %9.3g %9.3g %6.2f %9s  %s\n", p.name.c_str(),
                t_range, alt_range, p.h.size(), static_cast<double>(p.h.size()) / duration,
                Percentile(p.h, 0.1), Percentile(p.h, 0.5), Percentile(p.h, 0.9), order_mean, fails,
                top.c_str());
  }
  return 0;
}
