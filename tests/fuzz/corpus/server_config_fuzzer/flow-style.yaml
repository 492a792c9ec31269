server_id: fuzz
network: loopback
data_dir: ""
table_dirs: [aero, ../tables]
limits: {max_sessions: 8, max_queue_depth: 16}
