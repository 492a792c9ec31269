#!/usr/bin/python3
"""SM1 against SM2 on a mission: three runs, figures and the spectral similarity indices.

Usage: /usr/bin/python3 scripts/compare_models.py PARASIM MISSION.yaml OUT_DIR

PARASIM is the `parasim` executable, MISSION.yaml a mission with `sm2` maps (the ARD mission,
config/missions/ard.yaml). Runs, into OUT_DIR:
  sm1.csv            parasim run MISSION --model sm1
  sm2.csv            parasim run MISSION --model sm2 (no turbulence)
  sm2_turbulent.csv  the same with light Dryden turbulence (seed 1), from a copy of the mission
                     with a top-level `sm2: {turbulence: ...}` map added
then writes the figures (PNG) and prints, as a Markdown table, the event altitudes, the peaks,
and the indices of similarity I1..I3 of the pitch rate q (`parasim spectrum`) in a drogue
window and a main window. docs/sm1-vs-sm2.md is made from its output.

Needs matplotlib and numpy: Debian's python3-matplotlib, hence /usr/bin/python3.
Exit status: 0 done, 1 a run failed, 2 bad arguments.
"""

import csv
import os
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

WINDOWS = {"drogue": (20.0, 80.0), "main": (200.0, 650.0)}
TURBULENCE_ENTRY = "\n  turbulence: {seed: 1, exceedance: light}\n"


def run(cmd):
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
        sys.exit(1)
    return result.stdout


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) if re.match(r"^-?[0-9.eE+-]+$", x) else np.nan for x in r]
                     for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def events(stdout):
    table = {}
    for line in stdout.splitlines():
        m = re.match(r"^  (\w+)\s+([0-9.]+)\s+(-?[0-9.]+)\s+", line)
        if m and m.group(1) != "event":
            table[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    return table


def peaks(stdout):
    out = {}
    m = re.search(r"load factor\s+([0-9.]+) g", stdout)
    if m:
        out["load factor (g)"] = float(m.group(1))
    for chute, riser, canopy in re.findall(
            r"^  (\w+)\s+riser\s+([0-9.]+) kN.*canopy\s+([0-9.]+) kN", stdout, re.M):
        out[f"{chute} riser (kN)"] = float(riser)
        out[f"{chute} canopy (kN)"] = float(canopy)
    m = re.search(r"ground reached at t = ([0-9.]+) s", stdout)
    if m:
        out["time to the ground (s)"] = float(m.group(1))
    return out


def indices(parasim, a, b, window):
    out = run([parasim, "spectrum", a, b, "--signal", "q", "--from", str(window[0]), "--to",
               str(window[1]), "--max-frequency", "5"])
    return [float(re.search(rf"I{k} = ([0-9.eE+-]+)", out).group(1)) for k in (1, 2, 3)]


def figure(path, panels, title):
    fig = Figure(figsize=(9, 3.2 * len(panels)))
    for k, (ylabel, series, xlim) in enumerate(panels):
        ax = fig.add_subplot(len(panels), 1, k + 1)
        for label, t, y in series:
            ax.plot(t, y, label=label, linewidth=0.8)
        ax.set_ylabel(ylabel)
        ax.grid(True, linewidth=0.3)
        if xlim:
            ax.set_xlim(*xlim)
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    print(f"figure: {path}", file=sys.stderr)


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    parasim, mission, out_dir = argv[1:]
    os.makedirs(out_dir, exist_ok=True)
    mission_dir = os.path.dirname(os.path.abspath(mission))
    with open(mission) as f:
        text = f.read()
    # The turbulent copy lives in OUT_DIR: its table paths made absolute.
    text = re.sub(r"(table|aero_table): (\.\./[^\s#]+)",
                  lambda m: f"{m.group(1)}: {os.path.normpath(os.path.join(mission_dir, m.group(2)))}",
                  text)
    turbulent = os.path.join(out_dir, "mission_turbulent.yaml")
    # Light turbulence into the mission's top-level `sm2` map (added if it has none).
    if re.search(r"^sm2:\s*$", text, re.M):
        text = re.sub(r"^sm2:\s*$", "sm2:" + TURBULENCE_ENTRY, text, count=1, flags=re.M)
    else:
        text += "\nsm2:" + TURBULENCE_ENTRY
    with open(turbulent, "w") as f:
        f.write(text)

    runs = {}
    for name, model, path in (("SM1", "sm1", mission), ("SM2", "sm2", mission),
                              ("SM2, light turbulence", "sm2", turbulent)):
        csv_path = os.path.join(out_dir, name.split(",")[0].lower() +
                                ("_turbulent" if "turb" in name else "") + ".csv")
        stdout = run([parasim, "run", path, "--model", model, "--out", csv_path])
        runs[name] = (csv_path, stdout, load(csv_path))

    # Figures.
    def series(column, scale=1.0, names=runs):
        return [(n, runs[n][2]["time_s"], runs[n][2][column] * scale) for n in names
                if column in runs[n][2]]

    figure(os.path.join(out_dir, "trajectory.png"),
           [("altitude (m)", series("altitude_m"), None),
            ("airspeed (m/s)", series("airspeed_m_s"), (0, 200)),
            ("load factor (g)", series("load_factor_g"), (0, 200))],
           "ARD: SM1 and SM2, trajectory")
    figure(os.path.join(out_dir, "attitude_drogue.png"),
           [("alpha (deg)", series("alpha_deg"), WINDOWS["drogue"]),
            ("q (deg/s)", series("q_deg_s"), WINDOWS["drogue"]),
            ("drogue canopy alpha (deg)",
             series("drogue.canopy_alpha_deg", names=["SM2", "SM2, light turbulence"]),
             WINDOWS["drogue"])],
           "ARD under the drogue: capsule attitude")
    figure(os.path.join(out_dir, "attitude_main.png"),
           [("alpha (deg)", series("alpha_deg"), WINDOWS["main"]),
            ("q (deg/s)", series("q_deg_s"), WINDOWS["main"]),
            ("p (deg/s)", series("p_deg_s"), WINDOWS["main"])],
           "ARD under the mains: capsule attitude")
    figure(os.path.join(out_dir, "loads.png"),
           [("drogue riser (kN)", series("drogue.riser_force_N", 1e-3), (0, 20)),
            ("main riser (kN)", series("main.riser_force_N", 1e-3), (80, 110))],
           "ARD: riser loads at the openings")

    # Tables.
    names = list(runs)
    print("| event | " + " | ".join(f"{n}: t (s), h (m)" for n in names) + " |")
    print("|---|" + "---|" * len(names))
    event_tables = {n: events(runs[n][1]) for n in names}
    for event in event_tables["SM1"]:
        cells = []
        for n in names:
            t_h = event_tables[n].get(event)
            cells.append(f"{t_h[0]:.2f}, {t_h[1]:.0f}" if t_h else "-")
        print(f"| {event} | " + " | ".join(cells) + " |")
    print()
    peak_tables = {n: peaks(runs[n][1]) for n in names}
    print("| peak | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for key in peak_tables["SM1"]:
        print(f"| {key} | " + " | ".join(f"{peak_tables[n].get(key, float('nan')):g}"
                                          for n in names) + " |")
    print()
    print("| window | " + " | ".join(f"alpha, {n} (deg)" for n in names) +
          " | q rms (deg/s), " + " / ".join(names) + " | largest abs(p) (deg/s), " +
          " / ".join(names) + " |")
    print("|---|" + "---|" * (len(names) + 2))
    for window_name, (t0, t1) in WINDOWS.items():
        cells, q_rms, p_max = [], [], []
        for n in names:
            d = runs[n][2]
            sel = (d["time_s"] >= t0) & (d["time_s"] < t1)
            a = d["alpha_deg"][sel]
            cells.append(f"{a.min():.1f} to {a.max():.1f}")
            q_rms.append(f"{np.sqrt(np.mean(d['q_deg_s'][sel] ** 2)):.3g}")
            p_max.append(f"{np.max(np.abs(d['p_deg_s'][sel])):.3g}")
        print(f"| {window_name} {t0:g}-{t1:g} s | " + " | ".join(cells) + " | " +
              " / ".join(q_rms) + " | " + " / ".join(p_max) + " |")
    print()
    print("| window | pair (a / b) | I1 | I2 | I3 |")
    print("|---|---|---|---|---|")
    for window_name, window in WINDOWS.items():
        for a, b in (("SM1", "SM2"), ("SM1", "SM2, light turbulence"),
                     ("SM2, light turbulence", "SM2")):
            i1, i2, i3 = indices(parasim, runs[a][0], runs[b][0], window)
            print(f"| {window_name} {window[0]:g}-{window[1]:g} s | {a} / {b} | {i1:.3g} | "
                  f"{i2:.3f} | {i3:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
