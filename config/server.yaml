# parasim-server configuration. Every key may be left out (the defaults are shown) and every one
# can be overridden on the command line (parasim-server --help). Relative paths are relative to
# the folder of this file.

server_id: local              # [A-Za-z0-9_.-]{1,64}, not starting with '.': keys parasim/<id>/...
domain_id: 0                  # DDS domain, 0..232
network: all                  # all: Fast DDS' builtin transports; loopback: this host only
data_dir: ../data             # recordings of every session (docs/recording.md); "" for none
missions_dir: missions        # CREATE by mission name reads <missions_dir>/<name>.yaml
table_dirs: [aero]            # besides missions_dir, the only folders whose files an inline
                              # mission (CREATE with mission_yaml) may name as tables
qos_file: qos/parasim_qos.xml # QoS profiles by role
default_stream_rate_hz: 50    # state stream rate of a new session unless CREATE gives one
scheduler_threads: 2          # worker threads running the sessions' commands and clocks
bulk_threads: 2               # threads for bulk work (long STEP / RUN_UNTIL past their first
                              # slice, as-fast-as-possible sessions); 0: the workers do it
bulk_nice: 10                 # their nice value (0-19): interactive work preempts them
bulk_spare_cpu: false         # true: bulk threads keep off the lowest CPU, left to interactive
                              # work (lockstep STEPs beside a RUN_UNTIL; needs 2+ CPUs)
bulk_policy: nice             # nice: bulk threads at bulk_nice; idle: Linux SCHED_IDLE, CPU
                              # time only when nothing else wants it (with bulk_spare_cpu, for
                              # HIL rigs: docs/hil.md)
cpu_partition: while_bulk     # while_bulk: while bulk work runs on no more sessions than the
                              # CPUs but the lowest and the other threads need under 0.4 of a
                              # CPU, the bulk threads on those CPUs and every other thread on the
                              # lowest, so lockstep STEPs beside a RUN_UNTIL stay fast; always:
                              # that split for good (real-time sessions and commands then have
                              # one CPU); off: every thread on every CPU (docs/hil.md; 2+ CPUs)
log_level: info               # trace, debug, info, warn, error, off
checkpoint_interval_s: 0      # simulated seconds between checkpoints of every session, in its
                              # run folder as checkpoint.txt (docs/checkpoints.md); 0: none
recording_failure: continue   # a recording that cannot be written (disk full): the session
                              # keeps running unrecorded (continue) or is PAUSED (pause); either
                              # way a recording_failed event says so (docs/recording.md)
transport_watchdog_s: 30      # no pass of the transport's liveliness loop, or no discovery
                              # probe discovered (one every 10 s; at least 30 s), for this long:
                              # the transport is wedged (a Fast DDS 2.9 deadlock,
                              # docs/transport.md) and the server exits with code 70 for its
                              # supervisor to restart it; 0: no watch
limits:
  max_sessions: 256
  max_stream_rate_hz: 1000     # also the wall-clock cap of a RUN_UNTIL's or an as-fast-as-possible
                               # session's state stream (docs/protocol.md, "Streams")
  min_time_scale: 0.1
  max_time_scale: 100
  max_mission_yaml_bytes: 1048576
  max_queue_depth: 64                  # commands waiting on one session; beyond: RESOURCE_EXHAUSTED
  max_commands_per_s_per_client: 20000  # per client_id, bursts of twice that; 0: no limit (a lockstep client stepping as fast as it can sends about 10,000 STEPs a second)
  max_run_samples: 0                    # output samples of one run (from CREATE or RESET) at most:
                                        # the run then ends FINISHED (event run_limit); 0: no limit
security: {}                            # DDS Security (docs/security.md); {}: off. To turn it on,
                                        # name the server's files (scripts/make-security-demo.sh
                                        # DIR makes a demo set in DIR/server), e.g.
# security:
#   identity_ca: ../build/security/server/identity_ca.pem       # CA of every identity
#   certificate: ../build/security/server/cert.pem              # the server's identity
#   private_key: ../build/security/server/key.pem
#   permissions_ca: ../build/security/server/permissions_ca.pem # CA of the documents
#   governance: ../build/security/server/governance.p7s         # the domain's rules, signed
#   permissions: ../build/security/server/permissions.p7s       # what the server may do, signed
#   identity_crl: ../build/security/server/identity_crl.pem     # optional: revoked identities
# Hardware in the loop (docs/hil.md, "Watchdog"): a lockstep session that gets no STEP (or
# RUN_UNTIL) within this many wall seconds of the end of the last one reports a
# LOCKSTEP_WATCHDOG event, once per gap; with the pause, it is also PAUSED and refuses STEPs until
# a RESUME. 0: no watchdog. A session's own: SET watchdog_s, watchdog_pause.
lockstep_watchdog_s: 0
lockstep_watchdog_pause: false
