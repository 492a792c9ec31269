// cyclone_reader: reads parasim's state stream or session catalog with Eclipse Cyclone DDS (C API,
// types generated from idl/parasim.idl by Cyclone's `idlc -l c`), not with Fast DDS, and prints
// every valid sample it takes as one JSON line on stdout, with every field of the IDL type.
//
//   cyclone_reader --domain D --partition P --session S --topic state|info --count N --timeout S
//
// A parasim server publishes every session of one server with one writer per topic, in the
// partition parasim/<server_id>, the sessions being instances (docs/transport.md). Its writers
// filter for Fast DDS readers of the project's key-expression filter class; a Cyclone reader
// gets every session of the server and keeps those of session S itself (all if S is "*").
//
// Exits 0 after N samples, 3 if fewer came within S seconds, 2 for bad arguments, 1 if Cyclone
// DDS refused a call. Diagnostics go to stderr, one line each, prefixed "cyclone_reader:".
//
// Interop settings (docs/transport.md, "Interoperability with other DDS vendors"):
//   - the domain is created with an XML configuration for loopback (unicast discovery through
//     the peer 127.0.0.1, no multicast, the loopback interface only), unless CYCLONEDDS_URI is
//     set, in which case Cyclone reads that instead;
//   - topics parasim_state / parasim_session_info with the type names idlc gives,
//     parasim::idl::State / parasim::idl::SessionInfo (the names Fast DDS registers);
//   - a subscriber in partition P (parasim/<server_id>); reader QoS reliable, transient-local, keep-last 1, automatic
//     liveliness with an infinite lease (a writer's offered 2 s lease is compatible), data
//     representation XCDR1 (the types are @final; Fast DDS 2.9 writes XCDR1).
#include <dds/dds.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "parasim.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitDdsError = 1;
constexpr int kExitUsage = 2;
constexpr int kExitTimeout = 3;

// Loopback only, as parasim's `parasim.participant.loopback` Fast DDS profile (UDP bound to
// 127.0.0.1, initial peer 127.0.0.1):
//   - NetworkInterface 127.0.0.1 is required: left to choose, Cyclone takes the host's other
//     interface (eth0), advertises that address, and no Fast DDS writer ever matches.
//   - Discovery is unicast (lo has no MULTICAST flag): Cyclone sends SPDP to the peer 127.0.0.1
//     on the discovery ports of participant indices 0..MaxAutoParticipantIndex, where Fast DDS'
//     participants listen (20 rather than the default 9, for more Fast DDS participants on one
//     domain). ParticipantIndex auto gives this participant a well-known port as well, so that a
//     Fast DDS participant's initial peer 127.0.0.1 reaches it too (both directions).
constexpr const char* kLoopbackConfig =
    "<CycloneDDS><Domain Id=\"any\">"
    "<General>"
    "<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast>"
    "</General>"
    "<Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers>"
    "</Discovery>"
    "</Domain></CycloneDDS>";

struct Options {
  int domain = -1;
  std::string partition;
  std::string session = "*";
  std::string topic;
  long count = 1;
  double timeout_s = 10;
};

void Usage() {
  std::fprintf(stderr,
               "usage: cyclone_reader --domain D --partition P [--session S] --topic state|info "
               "--count N --timeout S\n");
}

bool ParseLong(const char* text, long* out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0') return false;
  *out = v;
  return true;
}

bool ParseDouble(const char* text, double* out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ParseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "cyclone_reader: %s needs a value\n", arg.c_str());
      return false;
    }
    const char* value = argv[++i];
    long n = 0;
    if (arg == "--domain") {
      if (!ParseLong(value, &n) || n < 0 || n > 229) {
        std::fprintf(stderr, "cyclone_reader: --domain '%s': allowed 0..229\n", value);
        return false;
      }
      o->domain = static_cast<int>(n);
    } else if (arg == "--partition") {
      o->partition = value;
    } else if (arg == "--session") {
      o->session = value;
    } else if (arg == "--topic") {
      o->topic = value;
      if (o->topic != "state" && o->topic != "info") {
        std::fprintf(stderr, "cyclone_reader: --topic '%s': allowed state, info\n", value);
        return false;
      }
    } else if (arg == "--count") {
      if (!ParseLong(value, &n) || n < 1) {
        std::fprintf(stderr, "cyclone_reader: --count '%s': allowed an integer >= 1\n", value);
        return false;
      }
      o->count = n;
    } else if (arg == "--timeout") {
      if (!ParseDouble(value, &o->timeout_s) || o->timeout_s <= 0) {
        std::fprintf(stderr, "cyclone_reader: --timeout '%s': allowed seconds > 0\n", value);
        return false;
      }
    } else {
      std::fprintf(stderr, "cyclone_reader: unknown option '%s'\n", arg.c_str());
      return false;
    }
  }
  if (o->domain < 0 || o->partition.empty() || o->topic.empty()) {
    std::fprintf(stderr, "cyclone_reader: --domain, --partition and --topic are required\n");
    return false;
  }
  return true;
}

// ----------------------------------------------------------------------------------- JSON output

class Json {
 public:
  void Key(const char* name) {
    if (!first_) out_ += ',';
    first_ = false;
    String(name);
    out_ += ':';
  }
  void String(const char* s) {
    out_ += '"';
    for (const char* p = s; *p != '\0'; ++p) {
      const unsigned char c = static_cast<unsigned char>(*p);
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += static_cast<char>(c);
      } else if (c < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out_ += buf;
      } else {
        out_ += static_cast<char>(c);
      }
    }
    out_ += '"';
  }
  // Round-trip exact (%.17g); NaN and infinities, which JSON lacks, as the strings "nan",
  // "inf", "-inf".
  void Double(double v) {
    if (std::isnan(v)) return String("nan");
    if (std::isinf(v)) return String(v > 0 ? "inf" : "-inf");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out_ += buf;
  }
  void Int(int64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%" PRId64, v);
    out_ += buf;
  }
  void Uint(uint64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%" PRIu64, v);
    out_ += buf;
  }
  void BeginObject() {
    out_ += '{';
    first_ = true;
  }
  void EndObject() {
    out_ += '}';
    first_ = false;
  }
  void BeginArray() {
    out_ += '[';
    first_ = true;
  }
  void EndArray() {
    out_ += ']';
    first_ = false;
  }
  void Comma() {
    if (!first_) out_ += ',';
    first_ = false;
  }
  const std::string& str() const { return out_; }

  void KeyString(const char* k, const char* v) {
    Key(k);
    String(v);
  }
  void KeyDouble(const char* k, double v) {
    Key(k);
    Double(v);
  }
  void KeyInt(const char* k, int64_t v) {
    Key(k);
    Int(v);
  }
  void KeyUint(const char* k, uint64_t v) {
    Key(k);
    Uint(v);
  }

 private:
  std::string out_;
  bool first_ = true;
};

std::string ToJson(const parasim_idl_State& s) {
  Json j;
  j.BeginObject();
  j.KeyString("server_id", s.server_id);
  j.KeyString("session_id", s.session_id);
  j.KeyUint("run", s.run);
  j.KeyUint("seq", s.seq);
  j.KeyDouble("sim_time_s", s.sim_time_s);
  j.KeyInt("wall_time_ns", s.wall_time_ns);
  j.KeyDouble("north_m", s.north_m);
  j.KeyDouble("east_m", s.east_m);
  j.KeyDouble("altitude_m", s.altitude_m);
  j.KeyDouble("v_north_m_s", s.v_north_m_s);
  j.KeyDouble("v_east_m_s", s.v_east_m_s);
  j.KeyDouble("v_down_m_s", s.v_down_m_s);
  j.KeyDouble("airspeed_m_s", s.airspeed_m_s);
  j.KeyDouble("e0", s.e0);
  j.KeyDouble("e1", s.e1);
  j.KeyDouble("e2", s.e2);
  j.KeyDouble("e3", s.e3);
  j.KeyDouble("roll_deg", s.roll_deg);
  j.KeyDouble("pitch_deg", s.pitch_deg);
  j.KeyDouble("yaw_deg", s.yaw_deg);
  j.KeyDouble("p_deg_s", s.p_deg_s);
  j.KeyDouble("q_deg_s", s.q_deg_s);
  j.KeyDouble("r_deg_s", s.r_deg_s);
  j.KeyDouble("alpha_deg", s.alpha_deg);
  j.KeyDouble("beta_deg", s.beta_deg);
  j.KeyDouble("flight_path_deg", s.flight_path_deg);
  j.KeyDouble("load_factor_g", s.load_factor_g);
  j.Key("parachutes");
  j.BeginArray();
  for (uint32_t i = 0; i < s.parachutes._length; ++i) {
    const parasim_idl_ParachuteState& p = s.parachutes._buffer[i];
    j.Comma();
    j.BeginObject();
    j.KeyString("name", p.name);
    j.KeyInt("stage", p.stage);
    j.KeyInt("status", static_cast<int64_t>(p.status));
    j.KeyDouble("drag_area_m2", p.drag_area_m2);
    j.KeyDouble("drag_N", p.drag_N);
    j.KeyDouble("riser_force_N", p.riser_force_N);
    j.KeyDouble("canopy_alpha_deg", p.canopy_alpha_deg);
    j.KeyDouble("canopy_roll_deg", p.canopy_roll_deg);
    j.KeyDouble("canopy_pitch_deg", p.canopy_pitch_deg);
    j.KeyDouble("canopy_yaw_deg", p.canopy_yaw_deg);
    j.KeyDouble("bridle_force_N", p.bridle_force_N);
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  return j.str();
}

std::string ToJson(const parasim_idl_SessionInfo& s) {
  Json j;
  j.BeginObject();
  j.KeyString("server_id", s.server_id);
  j.KeyString("session_id", s.session_id);
  j.KeyUint("run", s.run);
  j.KeyUint("seq", s.seq);
  j.KeyDouble("sim_time_s", s.sim_time_s);
  j.KeyInt("wall_time_ns", s.wall_time_ns);
  j.KeyString("mission_name", s.mission_name);
  j.KeyString("model", s.model);
  j.KeyInt("clock_mode", static_cast<int64_t>(s.clock_mode));
  j.KeyDouble("time_scale", s.time_scale);
  j.KeyInt("status", static_cast<int64_t>(s.status));
  j.KeyString("fault_reason", s.fault_reason);
  j.KeyDouble("stream_rate_hz", s.stream_rate_hz);
  j.KeyInt("created_wall_time_ns", s.created_wall_time_ns);
  j.KeyString("key_expr_prefix", s.key_expr_prefix);
  j.EndObject();
  return j.str();
}

// ------------------------------------------------------------------------------------- DDS calls

const char* PolicyName(uint32_t id) {
  switch (id) {
    case DDS_DURABILITY_QOS_POLICY_ID:
      return "durability";
    case DDS_DEADLINE_QOS_POLICY_ID:
      return "deadline";
    case DDS_OWNERSHIP_QOS_POLICY_ID:
      return "ownership";
    case DDS_LIVELINESS_QOS_POLICY_ID:
      return "liveliness";
    case DDS_PARTITION_QOS_POLICY_ID:
      return "partition";
    case DDS_RELIABILITY_QOS_POLICY_ID:
      return "reliability";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID:
      return "destination order";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID:
      return "type consistency";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID:
      return "data representation";
    default:
      return "other";
  }
}

bool Check(dds_return_t rc, const char* what) {
  if (rc >= 0) return true;
  std::fprintf(stderr, "cyclone_reader: %s failed: %s\n", what, dds_strretcode(rc));
  return false;
}

int Run(const Options& o) {
  const char* env_uri = std::getenv("CYCLONEDDS_URI");
  if (env_uri == nullptr || *env_uri == '\0') {
    const dds_entity_t domain =
        dds_create_domain(static_cast<dds_domainid_t>(o.domain), kLoopbackConfig);
    if (!Check(domain, "dds_create_domain")) return kExitDdsError;
  }
  const dds_entity_t participant =
      dds_create_participant(static_cast<dds_domainid_t>(o.domain), nullptr, nullptr);
  if (!Check(participant, "dds_create_participant")) return kExitDdsError;

  const bool state = o.topic == "state";
  const dds_topic_descriptor_t* descriptor =
      state ? &parasim_idl_State_desc : &parasim_idl_SessionInfo_desc;
  const char* topic_name = state ? "parasim_state" : "parasim_session_info";
  const dds_entity_t topic =
      dds_create_topic(participant, descriptor, topic_name, nullptr, nullptr);
  if (!Check(topic, "dds_create_topic")) return kExitDdsError;

  dds_qos_t* sub_qos = dds_create_qos();
  dds_qset_partition1(sub_qos, o.partition.c_str());
  const dds_entity_t subscriber = dds_create_subscriber(participant, sub_qos, nullptr);
  dds_delete_qos(sub_qos);
  if (!Check(subscriber, "dds_create_subscriber")) return kExitDdsError;

  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  const dds_entity_t reader = dds_create_reader(subscriber, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (!Check(reader, "dds_create_reader")) return kExitDdsError;

  if (!Check(
          dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS |
                                          DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS),
          "dds_set_status_mask")) {
    return kExitDdsError;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  if (!Check(waitset, "dds_create_waitset") ||
      !Check(dds_waitset_attach(waitset, reader, reader), "dds_waitset_attach")) {
    return kExitDdsError;
  }
  std::fprintf(stderr, "cyclone_reader: reading %s in partition '%s' (session %s) on domain %d\n",
               topic_name, o.partition.c_str(), o.session.c_str(), o.domain);

  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(o.timeout_s * 1e9);
  long printed = 0;
  constexpr size_t kBatch = 16;
  while (printed < o.count) {
    const dds_time_t now = dds_time();
    if (now >= deadline) break;
    dds_attach_t triggered[1];
    const dds_return_t woke = dds_waitset_wait(waitset, triggered, 1, deadline - now);
    if (!Check(woke, "dds_waitset_wait")) return kExitDdsError;

    uint32_t status = 0;
    dds_read_status(reader, &status,
                    DDS_SUBSCRIPTION_MATCHED_STATUS | DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS);
    if (status & DDS_SUBSCRIPTION_MATCHED_STATUS) {
      dds_subscription_matched_status_t m;
      dds_get_subscription_matched_status(reader, &m);
      std::fprintf(stderr, "cyclone_reader: %u writer(s) matched\n", m.current_count);
    }
    if (status & DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS) {
      dds_requested_incompatible_qos_status_t q;
      dds_get_requested_incompatible_qos_status(reader, &q);
      // Partition: a writer of another server on the same topic (normal, as with Fast DDS).
      std::fprintf(stderr,
                   "cyclone_reader: %u incompatible writer(s) so far, the last one by %s (policy "
                   "id %u)\n",
                   q.total_count, PolicyName(q.last_policy_id), q.last_policy_id);
    }

    for (;;) {
      void* samples[kBatch] = {nullptr};  // nullptr: Cyclone loans the samples
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (!Check(n, "dds_take")) return kExitDdsError;
      if (n == 0) break;
      for (dds_return_t i = 0; i < n && printed < o.count; ++i) {
        if (!infos[i].valid_data) continue;
        const char* session_id =
            state ? static_cast<const parasim_idl_State*>(samples[i])->session_id
                  : static_cast<const parasim_idl_SessionInfo*>(samples[i])->session_id;
        if (o.session != "*" && o.session != session_id) continue;  // another session's
        const std::string line =
            state ? ToJson(*static_cast<const parasim_idl_State*>(samples[i]))
                  : ToJson(*static_cast<const parasim_idl_SessionInfo*>(samples[i]));
        std::fprintf(stdout, "%s\n", line.c_str());
        std::fflush(stdout);
        ++printed;
      }
      dds_return_loan(reader, samples, n);
      if (printed >= o.count) break;
    }
  }
  dds_delete(DDS_CYCLONEDDS_HANDLE);  // the domain and everything in it
  if (printed < o.count) {
    std::fprintf(stderr, "cyclone_reader: timeout after %g s with %ld of %ld sample(s)\n",
                 o.timeout_s, printed, o.count);
    return kExitTimeout;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!ParseArgs(argc, argv, &options)) {
    Usage();
    return kExitUsage;
  }
  return Run(options);
}
