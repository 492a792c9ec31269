// flight_computer: an example parachute deployment computer in the loop (docs/hil.md). It sees
// the vehicle only as its avionics would: the session's sensor streams (IMU, barometer) and
// nothing of the simulated truth, and acts only through the mission's pyro channels (FIRE). It
// owns the clock: a LOCKSTEP session, advanced one control period at a time (STEP), the sensors
// of each period read before the next.
//
// The sequence (defaults for config/missions/ard_hil.yaml, the ARD of docs/ard-reference.md):
//   1. armed below --arm-altitude-m (baro), it fires `mortar` once the dynamic pressure, from the
//      accelerometers' drag deceleration q = m |f| / (C_D S), has stayed below --trigger-q-pa
//      for --confirm samples;
//   2. the drogue's reefing-line cutters --drogue-disreef-s after the mortar;
//   3. at the baro altitude --drogue-release-altitude-m: the drogue's bridle cutters and the
//      main mortar;
//   4. the mains' reefing-line cutters --main-disreef1-s and --main-disreef2-s after the main
//      mortar;
//   5. at the baro altitude --main-bridle-cut-altitude-m: one main bridle cutter;
//   then it stops --run-on-s later (or at the baro altitude --stop-altitude-m, or at the end of
//   the run).
//
//   flight_computer [--domain D] [--server ID] [--loopback] [--mission NAME] [--session ID]
//                   [--step-s S] [--keep] [--json] ...
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "common/cli_checks.h"
#include "parasim/client/parasim_client.h"
#include "tools/connection.h"
#include "tools/format.h"

namespace {

namespace client = parasim::client;
namespace tools = parasim::tools;
using parasim::StatusOr;
using Clock = std::chrono::steady_clock;

struct Settings {
  double vehicle_mass_kg = 2716;     // ARD at mortar fire
  double vehicle_cd_area_m2 = 5.45;  // C_X S near the capsule's trim (0.885 x 6.16 m^2)
  double arm_altitude_m = 20000;
  double trigger_q_Pa = 4000;
  int confirm = 3;
  double drogue_disreef_s = 9.33;  // after the mortar: 9.34 s less the cutters' 10 ms
  double drogue_release_altitude_m = 6461;
  double main_disreef1_s = 7.31;   // after the main mortar: 1.32 + 6.00 - 0.01
  double main_disreef2_s = 13.56;  // 1.32 + 12.25 - 0.01
  double main_bridle_cut_altitude_m = 5360;
  double run_on_s = 2;
  std::optional<double> stop_altitude_m;
  std::string imu = "imu";
  std::string baro = "baro";
};

struct Firing {
  std::string channel;
  double sim_time_s = 0;       // the step boundary it was fired at
  double baro_altitude_m = 0;  // what the computer believed
  double q_estimate_Pa = 0;
};

// The deployment logic: sensor samples in, channels to fire out. No clock but the samples'.
class DeploymentLogic {
 public:
  explicit DeploymentLogic(Settings s) : s_(std::move(s)) {}

  // One sample (in time order); returns the channels to fire now.
  void Feed(const client::SensorReading& r) {
    if (r.sensor_name == s_.imu && r.kind == client::SensorKind::kImu) {
      const double f = std::sqrt(r.specific_force_m_s2[0] * r.specific_force_m_s2[0] +
                                 r.specific_force_m_s2[1] * r.specific_force_m_s2[1] +
                                 r.specific_force_m_s2[2] * r.specific_force_m_s2[2]);
      q_Pa_ = s_.vehicle_mass_kg * f / s_.vehicle_cd_area_m2;
      if (!mortar_s_ && baro_m_ && *baro_m_ <= s_.arm_altitude_m) {
        below_ = q_Pa_ <= s_.trigger_q_Pa ? below_ + 1 : 0;
        if (below_ >= s_.confirm) Fire("mortar", r.sim_time_s);
      }
    } else if (r.sensor_name == s_.baro && r.kind == client::SensorKind::kBarometer) {
      baro_m_ = r.pressure_altitude_m;
      // Two samples in a row below a threshold: one noisy sample does not fire a pyro.
      if (mortar_s_ && !drogue_released_) {
        drogue_low_ = *baro_m_ <= s_.drogue_release_altitude_m ? drogue_low_ + 1 : 0;
        if (drogue_low_ >= 2) {
          drogue_released_ = true;
          Fire("drogue_bridle_cutters", r.sim_time_s);
          Fire("main_mortar", r.sim_time_s);
        }
      }
      if (main_s_ && !main_bridle_cut_) {
        main_low_ = *baro_m_ <= s_.main_bridle_cut_altitude_m ? main_low_ + 1 : 0;
        if (main_low_ >= 2) {
          main_bridle_cut_ = true;
          Fire("main_bridle_cutter", r.sim_time_s);
          done_after_s_ = r.sim_time_s + s_.run_on_s;
        }
      }
    }
    last_time_s_ = std::max(last_time_s_, r.sim_time_s);
  }

  // The timers, at a step boundary of time t.
  void Tick(double t) {
    if (mortar_s_ && !drogue_disreefed_ && t + 1e-9 >= *mortar_s_ + s_.drogue_disreef_s) {
      drogue_disreefed_ = true;
      Fire("drogue_reefing_cutters", t);
    }
    if (main_s_ && !main_disreef1_ && t + 1e-9 >= *main_s_ + s_.main_disreef1_s) {
      main_disreef1_ = true;
      Fire("main_reefing_cutters_1", t);
    }
    if (main_s_ && !main_disreef2_ && t + 1e-9 >= *main_s_ + s_.main_disreef2_s) {
      main_disreef2_ = true;
      Fire("main_reefing_cutters_2", t);
    }
  }

  bool Done(double t) const {
    if (done_after_s_ && t + 1e-9 >= *done_after_s_) return true;
    return s_.stop_altitude_m && baro_m_ && *baro_m_ <= *s_.stop_altitude_m;
  }

  std::vector<Firing> TakeFirings() {
    std::vector<Firing> out;
    out.swap(to_fire_);
    return out;
  }
  const std::vector<Firing>& fired() const { return fired_; }
  std::optional<double> baro_altitude_m() const { return baro_m_; }

 private:
  void Fire(const std::string& channel, double t) {
    if (channel == "mortar") mortar_s_ = t;
    if (channel == "main_mortar") main_s_ = t;
    Firing f{channel, t, baro_m_.value_or(NAN), q_Pa_};
    to_fire_.push_back(f);
    fired_.push_back(f);
  }

  Settings s_;
  double q_Pa_ = 0;
  int below_ = 0, drogue_low_ = 0, main_low_ = 0;
  std::optional<double> baro_m_;
  std::optional<double> mortar_s_, main_s_, done_after_s_;
  bool drogue_disreefed_ = false, drogue_released_ = false;
  bool main_disreef1_ = false, main_disreef2_ = false, main_bridle_cut_ = false;
  double last_time_s_ = 0;
  std::vector<Firing> to_fire_, fired_;
};

}  // namespace

int main(int argc, char** argv) {
  tools::ConnectionFlags connection;
  bool json = false, keep = false;
  std::string mission = "ard_hil";
  std::string session = "fc-" + std::to_string(::getpid());
  double step_s = 0.02;
  double timeout_s = 10;
  double fire_timeout_s = 1;
  int fire_attempts = 5;
  int lose_fire_replies = 0;
  double max_time_s = 900;
  Settings s;

  CLI::App app{
      "flight_computer: an example parachute deployment computer in the loop: reads the "
      "session's IMU and barometer streams only, fires the mission's pyro channels, steps a "
      "LOCKSTEP session",
      "flight_computer"};
  tools::AddConnectionFlags(&app, &connection);
  app.add_option("--mission", mission, "Mission of the session to create")->capture_default_str();
  app.add_option("--session", session, "Id of the session to create")->capture_default_str();
  app.add_option("--step-s", step_s, "Control period: simulated seconds per STEP")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--max-time-s", max_time_s, "Stop at this simulated time at the latest")
      ->capture_default_str();
  app.add_option("--vehicle-mass-kg", s.vehicle_mass_kg)->capture_default_str();
  app.add_option("--vehicle-cd-area-m2", s.vehicle_cd_area_m2, "C_D S of the vehicle alone")
      ->capture_default_str();
  app.add_option("--arm-altitude-m", s.arm_altitude_m)->capture_default_str();
  app.add_option("--trigger-q-pa", s.trigger_q_Pa, "Mortar below this dynamic pressure")
      ->capture_default_str();
  app.add_option("--confirm", s.confirm, "IMU samples in a row below the trigger")
      ->capture_default_str();
  app.add_option("--drogue-disreef-s", s.drogue_disreef_s)->capture_default_str();
  app.add_option("--drogue-release-altitude-m", s.drogue_release_altitude_m)->capture_default_str();
  app.add_option("--main-disreef1-s", s.main_disreef1_s)->capture_default_str();
  app.add_option("--main-disreef2-s", s.main_disreef2_s)->capture_default_str();
  app.add_option("--main-bridle-cut-altitude-m", s.main_bridle_cut_altitude_m)
      ->capture_default_str();
  app.add_option("--run-on-s", s.run_on_s, "Simulated seconds after the last action")
      ->capture_default_str();
  app.add_option("--stop-altitude-m", s.stop_altitude_m, "Stop at this baro altitude instead");
  app.add_option("--imu", s.imu, "Name of the IMU sensor")->capture_default_str();
  app.add_option("--baro", s.baro, "Name of the barometer")->capture_default_str();
  app.add_flag("--keep", keep, "Keep the session (default: delete it)");
  app.add_flag("--json", json, "One JSON object with what was fired");
  app.add_option("--timeout,-t", timeout_s, "Seconds to wait for the server, a reply, a sample")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--fire-timeout", fire_timeout_s,
                 "Seconds to wait for a FIRE's reply before sending it again")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--fire-attempts", fire_attempts, "FIREs of one channel at most (1: no retry)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--lose-fire-replies", lose_fire_replies,
                 "For tests: take the first reply to each of the first N channels fired as "
                 "lost (the server got the FIRE), to exercise the retry")
      ->capture_default_str()
      ->check(parasim::cli::kNonNegative);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? tools::kExitOk : tools::kExitUsage;
  }
  tools::SetDdsLoggingFor(connection);
  const auto timeout = std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  const auto fire_timeout =
      std::chrono::milliseconds(static_cast<long long>(fire_timeout_s * 1000));
  auto fail = [&](const char* what, const StatusOr<client::ReplyResult>& r) {
    const std::string why = !r.ok()
                                ? r.status().ToString()
                                : std::string(parasim::StatusCodeName(r->code)) + ": " + r->message;
    std::fprintf(stderr, "flight_computer: %s: %s\n", what, why.c_str());
    return !r.ok() ? tools::ExitCodeFor(r.status()) : tools::kExitServerError;
  };

  try {
    client::Client c(tools::ClientOptionsFor(connection, client::DefaultClientId("fc")));
    if (parasim::Status st = c.WaitForServer(timeout); !st.ok()) {
      std::fprintf(stderr, "flight_computer: %s\n", st.ToString().c_str());
      return tools::kExitNoServer;
    }
    // The session's sensor writer comes with its first catalog entry, at CREATE; the reader
    // gets its first samples when it matches (transient-local: the latest of each sensor).
    client::SensorReader sensors = c.OpenSensors(session);
    client::CreateRequest create;
    create.session_id = session;
    create.mission_name = mission;
    create.clock_mode = client::ClockMode::kLockstep;
    const StatusOr<client::ReplyResult> created = c.Create(create, timeout);
    if (!created.ok() || !created->ok()) return fail("CREATE", created);
    const std::uint32_t run = created->sessions.empty() ? 0 : created->sessions[0].run;
    if (parasim::Status st = sensors.WaitForWriter(timeout); !st.ok()) {
      std::fprintf(stderr, "flight_computer: %s\n", st.ToString().c_str());
      return tools::kExitNoServer;
    }

    DeploymentLogic logic(s);
    std::map<std::string, double> last_sample_s;  // per sensor
    int rc = tools::kExitOk;
    std::vector<double> step_us;
    long missing = 0;
    long lost_replies = 0;
    long fire_retries = 0;
    // Sensor samples of this run, taken as they come, and the newest time of each sensor.
    std::vector<client::SensorReading> inbox;
    auto take = [&] {
      for (client::SensorReading& r : sensors.Take()) {
        if (r.run != run) continue;
        last_sample_s[r.sensor_name] = std::max(last_sample_s[r.sensor_name], r.sim_time_s);
        inbox.push_back(std::move(r));
      }
    };
    // True once the IMU's and the baro's samples of boundary t are in.
    auto sensors_at = [&](double t) {
      return last_sample_s.count(s.imu) && last_sample_s[s.imu] + 1e-6 >= t &&
             last_sample_s.count(s.baro) && last_sample_s[s.baro] + 1e-6 >= t;
    };
    for (long k = 0;; ++k) {
      // The step boundary is the computer's own count of periods (it commands them); the
      // sensors of each boundary are read before it decides.
      const double t = static_cast<double>(k) * step_s;
      const auto deadline = Clock::now() + timeout;
      take();
      while (!sensors_at(t)) {
        if (Clock::now() >= deadline) {
          ++missing;
          std::fprintf(stderr, "flight_computer: no sensor samples of t = %.3f s in time\n", t);
          break;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(100));
        take();
      }
      // In time order; samples of one instant in name order (DDS hands over instances in no
      // fixed order), so that the same samples always give the same decisions.
      std::vector<client::SensorReading> batch;
      std::vector<client::SensorReading> later;
      for (client::SensorReading& r : inbox) {
        (r.sim_time_s <= t + 1e-6 ? batch : later).push_back(std::move(r));
      }
      inbox.swap(later);
      std::sort(batch.begin(), batch.end(),
                [](const client::SensorReading& a, const client::SensorReading& b) {
                  return a.sim_time_s != b.sim_time_s ? a.sim_time_s < b.sim_time_s
                                                      : a.sensor_name < b.sensor_name;
                });
      for (const client::SensorReading& r : batch) logic.Feed(r);
      logic.Tick(t);
      for (const Firing& f : logic.TakeFirings()) {
        // A FIRE whose reply does not come is sent again: the server fires a channel once, and
        // answers a repeated FIRE with OK and a note (docs/hil.md), so a retry cannot fire
        // twice. The simulation stands still between steps: a retry acts at the same boundary.
        auto fire = [&](int attempt) -> StatusOr<client::ReplyResult> {
          StatusOr<client::ReplyResult> reply = c.Fire(session, f.channel, fire_timeout);
          if (attempt == 0 && lose_fire_replies > 0) {  // a test's lost reply: the server has it
            --lose_fire_replies;
            return parasim::Status(parasim::StatusCode::kDeadlineExceeded,
                                   "the reply was dropped (--lose-fire-replies)");
          }
          return reply;
        };
        StatusOr<client::ReplyResult> r = fire(0);
        for (int attempt = 1; attempt < fire_attempts && !r.ok() &&
                              r.status().code() == parasim::StatusCode::kDeadlineExceeded;
             ++attempt) {
          ++fire_retries;
          std::fprintf(stderr, "flight_computer: FIRE %s: no reply in %.3f s; sending it again\n",
                       f.channel.c_str(), fire_timeout_s);
          r = fire(attempt);
        }
        if (!r.ok() || !r->ok()) return fail(("FIRE " + f.channel).c_str(), r);
        if (!r->message.empty()) {
          std::fprintf(stderr, "flight_computer: FIRE %s: %s\n", f.channel.c_str(),
                       r->message.c_str());
        }
        if (!json) {
          std::printf("t = %8.3f s  fire %-24s baro %8.1f m  q~ %7.0f Pa\n", f.sim_time_s,
                      f.channel.c_str(), f.baro_altitude_m, f.q_estimate_Pa);
        }
      }
      if (logic.Done(t) || t >= max_time_s) break;
      // The step is done when its reply comes, or when the sensors of its end are in: a reply
      // lost on the way (seen with Fast DDS 2.9, docs/hil.md) does not stop the loop.
      const auto start = Clock::now();
      client::CommandRequest step;
      step.kind = client::CommandKind::kStep;
      step.session_id = session;
      step.step_duration_s = step_s;
      std::future<StatusOr<client::ReplyResult>> reply = c.CallAsync(step, timeout);
      const double next = static_cast<double>(k + 1) * step_s;
      bool replied = false;
      while (true) {
        if (reply.wait_for(std::chrono::microseconds(100)) == std::future_status::ready) {
          replied = true;
          break;
        }
        take();
        if (sensors_at(next)) break;
        if (Clock::now() - start > timeout) break;
      }
      step_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
      if (replied) {
        const StatusOr<client::ReplyResult> r = reply.get();
        if (!r.ok()) return fail("STEP", r);
        if (!r->ok()) {
          if (r->code == parasim::StatusCode::kFailedPrecondition) break;  // the run has ended
          return fail("STEP", r);
        }
      } else if (sensors_at(next)) {
        ++lost_replies;  // stepped: its samples are in
      } else {
        std::fprintf(stderr, "flight_computer: STEP to t = %.3f s: no reply, no samples\n", next);
        return tools::kExitNoServer;
      }
    }
    std::sort(step_us.begin(), step_us.end());
    const double p50 = step_us.empty() ? 0 : step_us[step_us.size() / 2];
    const double p99 = step_us.empty() ? 0 : step_us[step_us.size() * 99 / 100];
    if (json) {
      tools::Json j;
      j.Begin()
          .Str("server_id", connection.server)
          .Str("session_id", session)
          .Uint("steps", step_us.size());
      j.Num("step_p50_us", p50).Num("step_p99_us", p99).Uint("late_samples", missing);
      j.Uint("steps_without_reply", lost_replies).Uint("fire_retries", fire_retries);
      j.Raw("fired", [&] {
        std::string a = "[";
        for (size_t i = 0; i < logic.fired().size(); ++i) {
          const Firing& f = logic.fired()[i];
          tools::Json o;
          o.Begin()
              .Str("channel", f.channel)
              .Num("sim_time_s", f.sim_time_s)
              .Num("baro_altitude_m", f.baro_altitude_m)
              .Num("q_estimate_Pa", f.q_estimate_Pa)
              .End();
          a += (i ? "," : "") + o.str();
        }
        return a + "]";
      }());
      j.End();
      std::printf("%s\n", j.str().c_str());
    } else {
      std::printf(
          "%zu steps of %.3f s; STEP round trip p50 %.0f us, p99 %.0f us; %ld without a "
          "reply (their samples came); %ld FIREs sent again\n",
          step_us.size(), step_s, p50, p99, lost_replies, fire_retries);
    }
    if (!keep) {
      const StatusOr<client::ReplyResult> r = c.Delete(session, timeout);
      if (!r.ok() || !r->ok()) rc = fail("DELETE", r);
    }
    return missing > 0 && rc == tools::kExitOk ? tools::kExitServerError : rc;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "flight_computer: %s\n", e.what());
    return tools::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flight_computer: cannot set up DDS: %s\n", e.what());
    return tools::kExitNoServer;
  }
}
