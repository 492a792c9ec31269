#!/usr/bin/python3
"""scripts/plot_campaign.py: its ellipse and rank correlation against closed forms, and the figures
it writes from a small runs.csv (exit 0, three PNGs), and bad input (exit 2)."""
import math
import os
import subprocess
import sys
import tempfile

scripts = sys.argv[1]
sys.path.insert(0, scripts)
import plot_campaign  # noqa: E402

failures = 0


def check(condition, what):
    global failures
    if not condition:
        failures += 1
        print("FAIL:", what)


# Four points on the axes of an ellipse turned 30 deg from north towards east (as the C++ test).
a, b, turn = 300.0, 100.0, math.radians(30)
north = [1000 + u * math.cos(turn) - v * math.sin(turn) for u, v in ((a, 0), (-a, 0), (0, b), (0, -b))]
east = [-50 + u * math.sin(turn) + v * math.cos(turn) for u, v in ((a, 0), (-a, 0), (0, b), (0, -b))]
cn, ce, major, minor, angle = plot_campaign.ellipse(north, east, 3)
check(abs(cn - 1000) < 1e-9 and abs(ce + 50) < 1e-9, "ellipse centre")
check(abs(major - 3 * a * math.sqrt(2 / 3)) < 1e-9, f"semi-major {major}")
check(abs(minor - 3 * b * math.sqrt(2 / 3)) < 1e-9, f"semi-minor {minor}")
check(abs(math.degrees(angle) - 30) < 1e-9, f"orientation {math.degrees(angle)}")
check(abs(plot_campaign.spearman([1, 2, 3, 4, 5], [20, 10, 40, 30, 50]) - 0.8) < 1e-12, "spearman")

with tempfile.TemporaryDirectory() as d:
    header = "run,seed,status,anomalies,x,ground_time_s,ground_north_m,ground_east_m," \
             "touchdown_airspeed_m_s,touchdown_v_down_m_s,peak_load_factor_g,main.peak_riser_force_N\n"
    with open(os.path.join(d, "runs.csv"), "w") as f:
        f.write(header)
        for i in range(20):
            status = "ok" if i != 3 else "failed: test"
            f.write(f"{i},{i:016x},\"{status}\",0,{i},{700 + i},{800 + 5 * i},{(-1) ** i * i},"
                    f"{7 + 0.01 * i},{7 + 0.01 * i},{3 + 0.1 * i},{90000 + 100 * i}\n")
    result = subprocess.run([sys.executable, os.path.join(scripts, "plot_campaign.py"), d],
                            capture_output=True, text=True)
    check(result.returncode == 0, f"exit {result.returncode}: {result.stderr}")
    for name in ("landing.png", "histograms.png", "sensitivity.png"):
        check(os.path.getsize(os.path.join(d, name)) > 1000, name)
    with open(os.path.join(d, "runs.csv"), "a") as f:
        f.write("20,x,\"ok\",0,oops,1,2,3,4,5,6,7\n")
    result = subprocess.run([sys.executable, os.path.join(scripts, "plot_campaign.py"), d],
                            capture_output=True, text=True)
    check(result.returncode == 2 and "runs.csv:22: x: 'oops' is not a number" in result.stderr,
          f"bad row: {result.returncode} {result.stderr}")
    result = subprocess.run([sys.executable, os.path.join(scripts, "plot_campaign.py"),
                             os.path.join(d, "missing")], capture_output=True, text=True)
    check(result.returncode == 2, "missing folder")

print("plot_campaign_test:", "FAILED" if failures else "passed")
sys.exit(1 if failures else 0)
