# A parasim server and a live monitor of its sessions.
#   docker compose -f docker/compose.yaml up --build
# DDS in containers: host networking lets discovery and data reach the host and other
# containers without port mappings; --ipc host (ipc: host) lets Fast DDS use shared memory
# between the containers and with processes on the host. See docker/README.md.
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: parasim:latest
    network_mode: host
    ipc: host
    command: ["--domain", "0"]
    volumes:
      - parasim-data:/data
    stop_signal: SIGTERM
    stop_grace_period: 10s
    # A server whose transport wedged exits with code 70 (docs/protocol.md): start it again.
    restart: on-failure
  monitor:
    image: parasim:latest
    network_mode: host
    ipc: host
    depends_on: [server]
    entrypoint: ["parasim-monitor", "--domain", "0", "--server", "local"]
    tty: true
volumes:
  parasim-data:
