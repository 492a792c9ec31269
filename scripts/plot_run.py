#!/usr/bin/python3
"""Figures of one parasim run, after Guglieri 2012 (figures of the ARD descent).

Usage: /usr/bin/python3 scripts/plot_run.py RUN.csv OUT_DIR

RUN.csv is the time history written by `parasim run --out` (one header line of column names with
their units, `time_s`, `altitude_m`, ..., and per parachute `<name>.status`, `<name>.riser_force_N`,
...). The PNG figures are written into OUT_DIR (created if needed) and their paths printed, one a
line. Exit status: 0 done, 2 bad input (missing or unreadable CSV, missing columns, unparsable
rows, output folder not writable).

Needs matplotlib (Agg backend) and numpy only: Debian's python3-matplotlib, hence /usr/bin/python3.
"""

import csv
import os
import re
import sys
import warnings

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

# Payload columns every figure set needs.
PAYLOAD_COLUMNS = [
    "time_s",
    "north_m",
    "east_m",
    "altitude_m",
    "airspeed_m_s",
    "load_factor_g",
    "flight_path_deg",
    "alpha_deg",
    "beta_deg",
]
# Numeric per-parachute columns (besides `<name>.status`).
PARACHUTE_COLUMNS = ["drag_area_m2", "canopy_force_N", "riser_force_N"]
# Written by SM2 runs only (`parasim run --model sm2`): the canopy's own attitude.
CANOPY_COLUMNS = ["canopy_alpha_deg", "canopy_pitch_deg", "canopy_yaw_deg", "bridle_force_N"]
STATUS_SUFFIX = ".status"
DPI = 120


class InputError(Exception):
    """A problem with the input the user can fix; reported as one line, exit status 2."""


def read_run(path):
    """Reads the CSV: returns (columns: dict name -> float array, statuses: dict parachute ->
    str array, parachute names in file order)."""
    try:
        with open(path, newline="") as f:
            header_line = f.readline()
            if not header_line.strip():
                raise InputError(f"{path}: empty file (expected a header line of column names)")
            header = [h.strip() for h in next(csv.reader([header_line]))]
            index = {name: i for i, name in enumerate(header)}
            parachutes = [h[: -len(STATUS_SUFFIX)] for h in header if h.endswith(STATUS_SUFFIX)]
            wanted = list(PAYLOAD_COLUMNS)
            for p in parachutes:
                wanted += [f"{p}.{c}" for c in PARACHUTE_COLUMNS]
                if f"{p}.{CANOPY_COLUMNS[0]}" in index:
                    wanted += [f"{p}.{c}" for c in CANOPY_COLUMNS]
            missing = [c for c in wanted if c not in index]
            if missing:
                raise InputError(
                    f"{path}: missing column(s) {', '.join(missing)}; "
                    f"is this a time history written by `parasim run --out`?"
                )
            # numpy's C parser, twice over the file (numbers, then the status words); row
            # numbers in its messages count the samples after the header line.
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
                numeric = np.loadtxt(
                    f, delimiter=",", usecols=[index[c] for c in wanted], dtype=float, ndmin=2
                )
                f.seek(0)
                status = np.loadtxt(
                    f,
                    delimiter=",",
                    skiprows=1,
                    usecols=[index[p + STATUS_SUFFIX] for p in parachutes] or [0],
                    dtype=str,
                    ndmin=2,
                )
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file") from None
    except ValueError as e:
        raise InputError(f"{path}: cannot parse the samples: {e}") from None
    if numeric.shape[0] == 0:
        raise InputError(f"{path}: no samples after the header line")
    columns = {name: numeric[:, i] for i, name in enumerate(wanted)}
    statuses = {p: status[:, i] for i, p in enumerate(parachutes)}
    return columns, statuses, parachutes


def deployed_interval(time_s, status):
    """(first, last) time at which the parachute is inflating or open, or None if never."""
    active = (status == "inflating") | (status == "open")
    if not active.any():
        return None
    where = np.flatnonzero(active)
    return time_s[where[0]], time_s[where[-1]]


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


class FigureWriter:
    def __init__(self, out_dir, mission_label):
        self.out_dir = out_dir
        self.label = mission_label
        self.written = []

    def new(self, nrows=1, sharex=False, height=4.8):
        fig = Figure(figsize=(7.5, height), layout="constrained")
        axes = fig.subplots(nrows, 1, sharex=sharex, squeeze=False)[:, 0]
        for ax in axes:
            ax.grid(True, alpha=0.4)
        return fig, axes

    def save(self, fig, name):
        path = os.path.join(self.out_dir, name)
        try:
            fig.savefig(path, dpi=DPI)
        except OSError as e:
            raise InputError(f"{path}: cannot write: {e.strerror}") from None
        self.written.append(path)


def plot_all(columns, statuses, parachutes, out):
    t = columns["time_s"]
    h = columns["altitude_m"]
    run = out.label

    def vs_altitude(key, xlabel, title, name):
        fig, (ax,) = out.new()
        ax.plot(columns[key], h, lw=1.0)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("altitude (m)")
        ax.set_title(f"{title} vs altitude{run}")
        out.save(fig, name)

    vs_altitude("airspeed_m_s", "airspeed (m/s)", "Airspeed", "airspeed_vs_altitude.png")
    vs_altitude("load_factor_g", "load factor (g)", "Load factor", "load_factor_vs_altitude.png")
    vs_altitude(
        "flight_path_deg", "flight-path angle (deg)", "Flight-path angle",
        "flight_path_vs_altitude.png",
    )

    fig, (ax,) = out.new()
    ax.plot(t, h, lw=1.0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("altitude (m)")
    ax.set_title(f"Altitude vs time{run}")
    out.save(fig, "altitude_vs_time.png")

    def per_parachute_vs_time(key, scale, ylabel, title, name):
        if not parachutes:
            return  # a ballistic run: nothing to show
        fig, (ax,) = out.new()
        for p in parachutes:
            ax.plot(t, columns[f"{p}.{key}"] * scale, lw=1.0, label=p)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title}{run}")
        ax.legend()
        out.save(fig, name)

    per_parachute_vs_time(
        "riser_force_N", 1e-3, "riser force (kN)", "Riser force", "riser_force_vs_time.png"
    )
    per_parachute_vs_time(
        "canopy_force_N", 1e-3, "canopy force (kN)", "Canopy drag force",
        "canopy_force_vs_time.png",
    )
    per_parachute_vs_time(
        "drag_area_m2", 1.0, "drag area $C_D S$ (m$^2$)", "Drag area", "drag_area_vs_time.png"
    )

    # One figure per parachute over the time it is deployed: the drogue's loads are an order of
    # magnitude below the mains' and would be lost in the common figure.
    for p in parachutes:
        interval = deployed_interval(t, statuses[p])
        fig, (ax,) = out.new()
        ax.plot(t, columns[f"{p}.riser_force_N"] * 1e-3, lw=1.0, label="riser force")
        ax.plot(t, columns[f"{p}.canopy_force_N"] * 1e-3, lw=1.0, label="canopy drag force")
        if interval is not None:
            t0, t1 = interval
            margin = max(0.02 * (t1 - t0), 0.5)
            ax.set_xlim(t0 - margin, t1 + margin)
            ax.set_title(f"{p}: riser and canopy force, deployed {t0:.2f}-{t1:.2f} s{run}")
        else:
            ax.set_title(f"{p}: riser and canopy force, never deployed{run}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("force (kN)")
        ax.legend()
        out.save(fig, f"forces_{safe_name(p)}_vs_time.png")

    fig, (ax,) = out.new(height=6.0)
    ax.plot(columns["east_m"], columns["north_m"], lw=1.0, label="track")
    ax.plot(columns["east_m"][0], columns["north_m"][0], "o", label="start")
    ax.plot(columns["east_m"][-1], columns["north_m"][-1], "s", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(f"Ground track{run}")
    ax.legend()
    out.save(fig, "ground_track.png")

    for p in parachutes:
        if f"{p}.canopy_alpha_deg" not in columns:
            continue
        interval = deployed_interval(t, statuses[p])
        if interval is None:
            continue
        t0, t1 = interval
        shown = (t >= t0) & (t <= t1)
        fig, (ax_a, ax_b, ax_c) = out.new(nrows=3, sharex=True, height=8.0)
        ax_a.plot(t[shown], columns[f"{p}.canopy_alpha_deg"][shown], lw=0.8)
        ax_a.set_ylabel("canopy angle of attack (deg)")
        ax_a.set_title(f"{p}: canopy attitude (SM2){run}")
        ax_b.plot(t[shown], columns[f"{p}.canopy_pitch_deg"][shown], lw=0.8, label="pitch")
        ax_b.plot(t[shown], columns[f"{p}.canopy_yaw_deg"][shown], lw=0.8, label="yaw")
        ax_b.set_ylabel("canopy attitude (deg)")
        ax_b.legend()
        ax_c.plot(t[shown], columns[f"{p}.riser_force_N"][shown] * 1e-3, lw=0.8, label="riser")
        ax_c.plot(t[shown], columns[f"{p}.bridle_force_N"][shown] * 1e-3, lw=0.8,
                  label="bridles (sum of tensions)")
        ax_c.set_ylabel("force (kN)")
        ax_c.set_xlabel("time (s)")
        ax_c.legend()
        out.save(fig, f"canopy_{safe_name(p)}_vs_time.png")

    fig, (ax_a, ax_b) = out.new(nrows=2, sharex=True, height=6.0)
    ax_a.plot(t, columns["alpha_deg"], lw=0.8)
    ax_a.set_ylabel("angle of attack (deg)")
    ax_a.set_title(f"Angle of attack and sideslip{run}")
    ax_b.plot(t, columns["beta_deg"], lw=0.8)
    ax_b.set_ylabel("sideslip (deg)")
    ax_b.set_xlabel("time (s)")
    out.save(fig, "alpha_beta_vs_time.png")


def main(argv):
    if len(argv) != 3:
        print(f"usage: {argv[0]} RUN.csv OUT_DIR", file=sys.stderr)
        return 2
    csv_path, out_dir = argv[1], argv[2]
    try:
        if os.path.isdir(csv_path):
            raise InputError(f"{csv_path}: is a folder, not a CSV file")
        if not os.path.exists(csv_path):
            raise InputError(f"{csv_path}: no such file")
        columns, statuses, parachutes = read_run(csv_path)
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise InputError(f"{out_dir}: cannot create the output folder: {e.strerror}") from None
        # Titles name the run after its file, unless it is the `run.csv` of `parasim run --plot`.
        stem = os.path.splitext(os.path.basename(csv_path))[0]
        out = FigureWriter(out_dir, "" if stem == "run" else f" ({stem})")
        plot_all(columns, statuses, parachutes, out)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for path in out.written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
