#!/usr/bin/python3
"""Figures of a parasim campaign (docs/campaign.md).

Usage: /usr/bin/python3 scripts/plot_campaign.py CAMPAIGN_DIR [--out DIR] [--quiet]

CAMPAIGN_DIR holds the runs.csv that `parasim campaign` wrote. The PNG figures go into DIR
(default CAMPAIGN_DIR) and their paths are printed, one a line (nothing with --quiet):
  landing.png      the landing points (north, east of the start) with the 1-, 2- and 3-sigma
                   dispersion ellipses of their sample covariance
  histograms.png   touchdown speed, peak load factor and each parachute's peak riser force
  sensitivity.png  Spearman's rank correlation of every dispersed input with each outcome
Runs whose status is not "ok" are drawn as crosses in the landing figure and counted in the
titles; outcomes they lack are left out.

Exit status: 0 done, 2 bad input (no runs.csv, missing columns, unparsable rows, output folder
not writable). Needs matplotlib (Agg backend) and numpy: Debian's python3-matplotlib.
"""

import argparse
import csv
import math
import os
import sys

FIXED = ("run", "seed", "status", "anomalies")
OUTCOMES_FIRST = "ground_time_s"


def fail(message):
    print(f"plot_campaign.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_runs(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if not rows or rows[0][:4] != list(FIXED) or OUTCOMES_FIRST not in rows[0]:
        fail(f"{path}: not a campaign's runs.csv (header run,seed,status,anomalies,...,ground_time_s,...)")
    header = rows[0]
    columns = {name: [] for name in header}
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            fail(f"{path}:{number}: {len(row)} cells, the header has {len(header)}")
        for name, cell in zip(header, row):
            if name in ("status", "seed"):
                columns[name].append(cell)
                continue
            try:
                columns[name].append(float(cell) if cell != "" else math.nan)
            except ValueError:
                fail(f"{path}:{number}: {name}: '{cell}' is not a number")
    split = header.index(OUTCOMES_FIRST)
    return header[4:split], header[split:], columns


def ranks(values):
    order = sorted(range(len(values)), key=lambda i: values[i])
    r = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = 0.5 * (i + j) + 1
        i = j + 1
    return r


def spearman(x, y):
    pairs = [(a, b) for a, b in zip(x, y) if math.isfinite(a) and math.isfinite(b)]
    if len(pairs) < 3:
        return math.nan
    ra, rb = ranks([p[0] for p in pairs]), ranks([p[1] for p in pairs])
    mean = (len(pairs) + 1) / 2
    sab = sum((a - mean) * (b - mean) for a, b in zip(ra, rb))
    saa = sum((a - mean) ** 2 for a in ra)
    sbb = sum((b - mean) ** 2 for b in rb)
    return sab / math.sqrt(saa * sbb) if saa > 0 and sbb > 0 else math.nan


def ellipse(north, east, k):
    """Centre, semi-axes and the major axis's angle from north (rad) of the k-sigma ellipse."""
    pts = [(n, e) for n, e in zip(north, east) if math.isfinite(n) and math.isfinite(e)]
    if len(pts) < 3:
        return None
    cn = sum(p[0] for p in pts) / len(pts)
    ce = sum(p[1] for p in pts) / len(pts)
    d = len(pts) - 1
    snn = sum((p[0] - cn) ** 2 for p in pts) / d
    see = sum((p[1] - ce) ** 2 for p in pts) / d
    sne = sum((p[0] - cn) * (p[1] - ce) for p in pts) / d
    mean = 0.5 * (snn + see)
    radius = math.sqrt(0.25 * (snn - see) ** 2 + sne ** 2)
    return cn, ce, k * math.sqrt(mean + radius), k * math.sqrt(max(0.0, mean - radius)), \
        0.5 * math.atan2(2 * sne, snn - see)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("campaign_dir")
    parser.add_argument("--out")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args()
    inputs, outcomes, col = read_runs(os.path.join(args.campaign_dir, "runs.csv"))
    out = args.out or args.campaign_dir
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(f"{out}: {e.strerror}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [s == "ok" for s in col["status"]]
    n_runs, n_bad = len(ok), ok.count(False)
    title = f"{n_runs} runs, {n_bad} not ok"
    written = []

    # Landing points and their dispersion ellipses (east to the right, north up).
    fig, ax = plt.subplots(figsize=(7, 6))
    north, east = col["ground_north_m"], col["ground_east_m"]
    ax.scatter([e for e, g in zip(east, ok) if g], [n for n, g in zip(north, ok) if g], s=8,
               label="landing points")
    bad = [(e, n) for e, n, g in zip(east, north, ok) if not g and math.isfinite(n)]
    if bad:
        ax.scatter([b[0] for b in bad], [b[1] for b in bad], marker="x", color="red", label="not ok")
    for k in (1, 2, 3):
        el = ellipse(north, east, k)
        if el is None:
            break
        cn, ce, a, b, angle = el
        ts = [2 * math.pi * i / 200 for i in range(201)]
        # Major axis at `angle` from north towards east.
        xs = [ce + a * math.cos(t) * math.sin(angle) + b * math.sin(t) * math.cos(angle) for t in ts]
        ys = [cn + a * math.cos(t) * math.cos(angle) - b * math.sin(t) * math.sin(angle) for t in ts]
        ax.plot(xs, ys, label=f"{k}-sigma ellipse ({a:.0f} x {b:.0f} m)")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Landing dispersion: {title}")
    path = os.path.join(out, "landing.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    written.append(path)

    # Histograms of the outcomes an engineer sizes against.
    names = ["touchdown_airspeed_m_s", "peak_load_factor_g"] + [o for o in outcomes if o.endswith(".peak_riser_force_N")]
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 2.4 * len(names)))
    for ax, name in zip(axes if len(names) > 1 else [axes], names):
        values = [v for v in col[name] if math.isfinite(v)]
        scale, unit = (1e-3, "kN") if name.endswith("_N") else (1.0, "")
        ax.hist([v * scale for v in values], bins=30)
        ax.set_xlabel(name.replace("_N", "_kN") if unit else name)
        ax.set_ylabel("runs")
        ax.grid(alpha=0.3)
    fig.suptitle(f"Outcomes: {title}")
    fig.tight_layout()
    path = os.path.join(out, "histograms.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    written.append(path)

    # Sensitivity: rank correlation of each input with each outcome that varies.
    def varies(values):  # beyond rounding (an altitude-triggered event's altitude does not)
        v = [x for x in values if math.isfinite(x)]
        return len(v) > 2 and max(v) - min(v) > 1e-9 * max(abs(x) for x in v)

    shown = [o for o in outcomes if varies(col[o])]
    matrix = [[spearman(col[i], col[o]) for o in shown] for i in inputs]
    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(shown) + 3), 0.5 * len(inputs) + 2.5))
    image = ax.imshow([[0 if math.isnan(v) else v for v in row] for row in matrix],
                      cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
    ax.set_xticks(range(len(shown)))
    ax.set_xticklabels(shown, rotation=90, fontsize=7)
    ax.set_yticks(range(len(inputs)))
    ax.set_yticklabels(inputs, fontsize=7)
    fig.colorbar(image, ax=ax, label="Spearman rank correlation")
    ax.set_title(f"Sensitivity: {title}")
    fig.tight_layout()
    path = os.path.join(out, "sensitivity.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    written.append(path)

    if not args.quiet:
        for p in written:
            print(p)


if __name__ == "__main__":
    main()
