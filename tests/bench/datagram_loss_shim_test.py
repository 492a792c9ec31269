#!/usr/bin/env python3
"""The datagram-loss shim of parasim_ctl_latency_bench (bench/datagram_loss_shim.cc), preloaded
into a Python child as the bench preloads it into parasim-server and parasim-ctl: of 4000 UDP
datagrams sent to a local socket, the fraction asked for is lost (within 4 standard deviations of
the binomial draw), with sendto and sendmsg alike, the sender is told every one was sent, and a
TCP stream passes whole.

Usage: datagram_loss_shim_test.py SHIM"""
import os
import subprocess
import sys

CHILD = r"""
import socket, sys
count = int(sys.argv[1])
rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
rx.bind(("127.0.0.1", 0))
rx.settimeout(0.5)
tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
reported = 0
for i in range(count):
    payload = b"x" * 64
    if i % 2:
        reported += tx.sendto(payload, rx.getsockname())
    else:
        reported += tx.sendmsg([payload], [], 0, rx.getsockname())
received = 0
try:
    while received < count:
        rx.recv(100)
        received += 1
except socket.timeout:
    pass
server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
server.bind(("127.0.0.1", 0))
server.listen(1)
client = socket.create_connection(server.getsockname())
peer, _ = server.accept()
client.sendall(b"y" * 100000)
client.close()
got = b""
while True:
    chunk = peer.recv(65536)
    if not chunk:
        break
    got += chunk
print(received, reported // 64, len(got))
"""


def run(shim, loss, count):
    env = dict(os.environ, LD_PRELOAD=shim, PARASIM_DATAGRAM_LOSS=str(loss))
    out = subprocess.run([sys.executable, "-c", CHILD, str(count)], env=env, capture_output=True,
                         text=True, timeout=60, check=True).stdout.split()
    return int(out[0]), int(out[1]), int(out[2])


def main():
    shim = sys.argv[1]
    failures = []
    count = 4000
    for loss in (0.0, 0.25):
        received, reported, tcp_bytes = run(shim, loss, count)
        lost = 1 - received / count
        sigma = (loss * (1 - loss) / count) ** 0.5
        print(f"loss {loss}: {received} of {count} received (lost {lost:.3f}), "
              f"{reported} reported sent, TCP {tcp_bytes} bytes")
        if abs(lost - loss) > 4 * sigma + 1e-9:
            failures.append(f"loss {loss}: lost {lost:.3f}")
        if reported != count:
            failures.append(f"loss {loss}: the sender was told {reported} of {count} were sent")
        if tcp_bytes != 100000:
            failures.append(f"loss {loss}: TCP delivered {tcp_bytes} of 100000 bytes")
    for f in failures:
        print("FAILED:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
