#!/usr/bin/python3
"""Figures of one parasim run, after Guglieri 2012 (figures of the ARD descent).

Usage: /usr/bin/python3 scripts/plot_run.py RUN.csv OUT_DIR [--run RUN.json] [--quiet]

RUN.csv is the time history written by `parasim run --out` or a server recording's state.csv (one
header line of column names with their units, `time_s`, `altitude_m`, ..., and per parachute
`<name>.status`, `<name>.stage`, `<name>.riser_force_N`, ...). The PNG figures are written into
OUT_DIR (created if needed) and their paths printed, one a line (nothing with --quiet).

RUN.json (written by `parasim run --plot`) names the mission and the model for the titles and lists
the events for the markers:
    {"mission": "ARD", "mission_file": "config/missions/ard.yaml", "model": "SM1",
     "events": [{"name": "drogue_snatch", "time_s": 3.34, "altitude_m": 13430.0, "what": "..."}]}
Without it the titles name the CSV file and the model its columns imply (SM2 writes the canopy
attitude, SM1 does not), and the markers are the status and stage changes of the parachutes.

Exit status: 0 done, 2 bad input (missing or unreadable files, missing columns, unparsable rows,
output folder not writable).

Needs matplotlib (Agg backend) and numpy only: Debian's python3-matplotlib, hence /usr/bin/python3.
"""

import argparse
import csv
import io
import json
import os
import re
import sys
import warnings

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib import transforms  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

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
PARACHUTE_COLUMNS = ["stage", "drag_area_m2", "canopy_force_N", "riser_force_N"]
# Written by SM2 runs only (`parasim run --model sm2`): the canopy's own attitude.
CANOPY_COLUMNS = ["canopy_alpha_deg", "canopy_pitch_deg", "canopy_yaw_deg", "bridle_force_N"]
STATUS_SUFFIX = ".status"
DPI = 120
# Min/max windows across a figure's width: about one per pixel column of the axes (7.5 in at
# 120 dpi, less the labels), so that an envelope is as sharp as a line where the signal is smooth.
ENVELOPE_WINDOWS = 700
# Crests up to this many windows apart are joined by the envelope's edges.
BRIDGE_REACH = 4
# Event labels closer than this fraction of the axis share one label: a column of vertical text
# across a figure's width, a line of text up its height.
LABEL_GAP = 0.018
LABEL_GAP_UP = 0.03


class InputError(Exception):
    """A problem with the input the user can fix; reported as one line, exit status 2."""


# ---- Pure helpers (tests/scripts/plot_run_test.py) ----------------------------------------------


def envelope(x, y, n_windows):
    """Min/max of y over n_windows equal windows of x's range: (window centres, min, max), empty
    windows left out. Drawn as a band, it shows a fast oscillation's extent and every peak where a
    line through all samples would be a solid smear and a decimated line would miss peaks."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if x.size == 0:
        return x, y, y
    lo, hi = x.min(), x.max()
    if hi == lo:
        return np.array([lo]), np.array([y.min()]), np.array([y.max()])
    width = (hi - lo) / n_windows
    k = np.minimum(((x - lo) / width).astype(int), n_windows - 1)
    order = np.argsort(k, kind="stable")
    k, y = k[order], y[order]
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    return lo + (k[starts] + 0.5) * width, np.minimum.reduceat(y, starts), np.maximum.reduceat(
        y, starts
    )


def bridge_oscillations(lo, hi, reach):
    """The envelope's edges from the per-window min and max. An oscillation whose period is near
    the window's has its crests in some windows and not in their neighbours, which makes the raw
    edges comb-like; the upper edge is therefore the larger of
      - the maxima closed (mathematical morphology: dilated, then eroded, over reach + 1
        windows), which fills every valley narrower than that and keeps peaks and monotone
        stretches as they are, and
      - straight lines joining the crests of the maxima (a window above its predecessor and not
        below its successor) at most `reach` windows apart, which follow a trend where closing
        would leave steps;
    and the lower edge likewise from the minima. A lone narrow peak would still get a lower edge
    bridged under it, drawing it as a band: so each edge is bridged only where the other one was
    bridged nearby (an oscillation moves both). Returns (lower, upper), lower <= lo, upper >= hi.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    if reach < 1 or hi.size < 3:
        return lo, hi
    half = max(reach // 2, 1)

    def sliding(values, reduce, pad, h):
        padded = np.concatenate([np.full(h, pad), values, np.full(h, pad)])
        return reduce(np.lib.stride_tricks.sliding_window_view(padded, 2 * h + 1), axis=1)

    def bridge_upper(v):
        # Dilated over the ends too (the maxima padded with -inf), then eroded back to the
        # windows: closing is then exact at the ends as well.
        padded = np.concatenate([np.full(half, -np.inf), v, np.full(half, -np.inf)])
        dilated = sliding(padded, np.max, -np.inf, half)
        closed = np.min(np.lib.stride_tricks.sliding_window_view(dilated, 2 * half + 1), axis=1)
        joined = v.copy()
        crests = np.flatnonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])) + 1
        for a, b in zip(crests[:-1], crests[1:]):
            if 1 < b - a <= reach:
                line = np.linspace(v[a], v[b], b - a + 1)
                joined[a : b + 1] = np.maximum(joined[a : b + 1], line)
        return np.maximum(closed, joined)

    def near(changed):
        return sliding(changed.astype(float), np.max, 0.0, reach) > 0

    upper = bridge_upper(hi)
    lower = -bridge_upper(-lo)
    return np.where(near(upper > hi), lower, lo), np.where(near(lower < lo), upper, hi)


def opening_window(time_s, status):
    """(snatch time, full-inflation time, fully_open) of one parachute from its status column:
    from the first sample out of `stowed` (the snatch starts the fill) to the first `open` one
    (the last stage's fill ended; `inflating` covers the reefed stages between). A canopy released
    before it opened fully ends at its last `inflating` sample, fully_open False. None if it was
    never deployed."""
    status = np.asarray(status)
    inflating = np.flatnonzero(status == "inflating")
    if inflating.size == 0:
        opened = np.flatnonzero(status == "open")
        if opened.size == 0:
            return None
        return time_s[opened[0]], time_s[opened[0]], True
    start = inflating[0]
    opened = np.flatnonzero(status[start:] == "open")
    if opened.size:
        return time_s[start], time_s[start + opened[0]], True
    return time_s[start], time_s[inflating[-1]], False


def canopy_axis_angles(pitch_deg, yaw_deg):
    """The canopy axis from the vertical, from its 3-2-1 Euler angles (Earth NED to frame C, x_C
    from the apex towards the confluence point): (tilt, lean north, lean east) in degrees.

    The axis from the confluence point to the apex is a = -x_C; x_C in Earth axes is the first row
    of the direction-cosine matrix, (cos th cos psi, cos th sin psi, -sin th). A canopy hanging
    straight above its payload has pitch -90 deg, where roll and yaw are undefined (gimbal lock)
    and jump by 180 deg as the canopy swings through the vertical; these angles are smooth there:
    tilt = angle(a, up) in [0, 180]; lean north and east = atan2(a_north, a_up) and
    atan2(a_east, a_up), the swing seen in the vertical planes facing east and north (signed,
    positive when the apex leans north or east; undefined only for a horizontal axis). Roll is
    not needed: it spins the canopy about its own axis."""
    th = np.radians(np.asarray(pitch_deg, dtype=float))
    psi = np.radians(np.asarray(yaw_deg, dtype=float))
    a_north = -np.cos(th) * np.cos(psi)
    a_east = -np.cos(th) * np.sin(psi)
    a_up = -np.sin(th)
    tilt = np.degrees(np.arctan2(np.hypot(a_north, a_east), a_up))
    return tilt, np.degrees(np.arctan2(a_north, a_up)), np.degrees(np.arctan2(a_east, a_up))


def group_close(positions, min_gap, side_by_side=True):
    """Indices of positions grouped for labelling (sorted by position): a group's label starts at
    its first position and takes min_gap per member (names side by side) or min_gap in all (one
    line); the next position joins the group if it falls inside that label."""
    order = sorted(range(len(positions)), key=lambda i: positions[i])
    groups = []
    for i in order:
        if groups:
            group = groups[-1]
            extent = min_gap * (len(group) if side_by_side else 1)
            if positions[i] - positions[group[0]] < extent:
                group.append(i)
                continue
        groups.append([i])
    return groups


def events_from_statuses(time_s, statuses, stages):
    """Events for the markers when no run description is given: every parachute's status and
    stage changes, as (name, time_s, index of the sample)."""
    events = []
    for p, status in statuses.items():
        stage = stages[p]
        for i in range(1, len(time_s)):
            if status[i] != status[i - 1]:
                word = {"inflating": "snatch", "open": "open", "released": "released"}.get(
                    status[i], status[i]
                )
                events.append((f"{p}_{word}", time_s[i], i))
            elif stage[i] != stage[i - 1]:
                events.append((f"{p}_stage{int(stage[i])}", time_s[i], i))
    return sorted(events, key=lambda e: e[1])


# ---- Input --------------------------------------------------------------------------------------


def read_run(path):
    """Reads the CSV: returns (columns: dict name -> float array, statuses: dict parachute ->
    str array, parachute names in file order)."""
    try:
        with open(path, newline="") as raw:
            text = raw.read()
        # A last line without its end of line is a row cut short (a recording whose server was
        # killed while writing, docs/recording.md): dropped with a warning.
        if text and not text.endswith("\n") and "\n" in text:
            cut = text.rindex("\n") + 1
            line_number = text.count("\n") + 1
            print(
                f"warning: {path}:{line_number}: the last line has no end of line: a row cut "
                f"short (the writer was stopped while writing); dropped",
                file=sys.stderr,
            )
            text = text[:cut]
        with io.StringIO(text, newline="") as f:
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


def read_run_info(path):
    """The run description (module docstring): (mission, model, [(event name, time_s)])."""
    try:
        with open(path) as f:
            info = json.load(f)
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not a run description (JSON): {e}") from None
    try:
        # A time of null (not finite where it was written) has no place on an axis.
        events = [
            (str(e["name"]), float(e["time_s"]))
            for e in info.get("events", [])
            if e["time_s"] is not None
        ]
        return str(info["mission"]), str(info["model"]), events
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(
            f"{path}: expected {{\"mission\", \"model\", \"events\": [{{\"name\", \"time_s\"}}]}}: "
            f"bad or missing {e}"
        ) from None


# ---- Drawing ------------------------------------------------------------------------------------


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def trace(ax, x, y, label=None, color=None, vertical=False, lw=1.0):
    """Draws y against x (against y on the vertical axis with vertical, x then being the
    altitude): a line where the samples are sparse enough to read, otherwise the min/max envelope
    over ENVELOPE_WINDOWS windows, a band with its edges, which a smooth signal turns into a line
    and an oscillation into its extent. Returns a legend handle."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    label = label if label else "_nolegend_"
    if color is None:
        # The colour cycle, counted per axes (lines and bands alike).
        cycle = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
        n = getattr(ax, "_parasim_traces", 0)
        ax._parasim_traces = n + 1
        color = cycle[n % len(cycle)]
    if np.count_nonzero(np.isfinite(y)) <= 2 * ENVELOPE_WINDOWS:
        if vertical:
            (line,) = ax.plot(y, x, lw=lw, color=color, label=label)
        else:
            (line,) = ax.plot(x, y, lw=lw, color=color, label=label)
        return line
    c, lo, hi = envelope(x, y, ENVELOPE_WINDOWS)
    lo, hi = bridge_oscillations(lo, hi, BRIDGE_REACH)
    # Edges through the windows' centres: a staircase would draw an oscillation of a few windows'
    # period as a row of bars.
    if vertical:
        ax.fill_betweenx(c, lo, hi, color=color, alpha=0.35, lw=0)
        ax.plot(lo, c, color=color, lw=0.7 * lw)
        ax.plot(hi, c, color=color, lw=0.7 * lw)
    else:
        ax.fill_between(c, lo, hi, color=color, alpha=0.35, lw=0)
        ax.plot(c, lo, color=color, lw=0.7 * lw)
        ax.plot(c, hi, color=color, lw=0.7 * lw)
    half = 0.5 * (np.nanmax(x) - np.nanmin(x)) / ENVELOPE_WINDOWS
    ax._parasim_window = (2 * half, vertical)
    return Patch(facecolor=color, edgecolor=color, alpha=0.6, label=label)


def legend(ax, handles, **kwargs):
    """A legend of the labelled handles, if any."""
    handles = [h for h in handles if h is not None and not h.get_label().startswith("_")]
    if handles:
        ax.legend(handles=handles, fontsize=8, **kwargs)


def mark_events(axes, events, labels=True, vertical=False):
    """Event lines across every axes (vertical at their time, or with vertical horizontal at
    their altitude); labels on the first axes, those too close to read apart sharing one."""
    ax0 = axes[0]
    lo, hi = ax0.get_ylim() if vertical else ax0.get_xlim()
    shown = [(name, pos) for name, pos in events if lo <= pos <= hi]
    for ax in axes:
        limits = ax.get_ylim() if vertical else ax.get_xlim()
        for _, pos in shown:
            if vertical:
                ax.axhline(pos, color="0.45", lw=0.6, ls="--", zorder=0.5)
            else:
                ax.axvline(pos, color="0.45", lw=0.6, ls="--", zorder=0.5)
        if vertical:
            ax.set_ylim(limits)
        else:
            ax.set_xlim(limits)
    if not labels or not shown:
        return
    # Outside the axes (above them, or right of them for altitude), where they hide no data.
    span = abs(hi - lo) or 1.0
    fractions = [abs(pos - lo) / span for _, pos in shown]
    gap = LABEL_GAP_UP if vertical else LABEL_GAP
    for group in group_close(fractions, gap, side_by_side=not vertical):
        names = [shown[i][0] for i in sorted(group)]
        pos = shown[min(group)][1]
        style = dict(fontsize=6.5, color="0.25", clip_on=False)
        if vertical:
            tr = transforms.blended_transform_factory(ax0.transAxes, ax0.transData)
            ax0.text(1.01, pos, ", ".join(names), transform=tr, ha="left", va="center", **style)
        else:
            tr = transforms.blended_transform_factory(ax0.transData, ax0.transAxes)
            ax0.text(pos, 1.01, "\n".join(names), transform=tr, rotation=90, ha="left",
                     va="bottom", linespacing=1.0, **style)


def mark_peak(ax, t, y, unit):
    """Marks the largest value of y; returns its legend handle (value and time)."""
    if y.size == 0 or not np.isfinite(y).any():
        return None
    i = int(np.nanargmax(y))
    (marker,) = ax.plot(t[i], y[i], "v", color="k", ms=5, zorder=6, ls="none",
                        label=f"peak {y[i]:.1f} {unit} at {t[i]:.2f} s")
    return marker


class FigureWriter:
    def __init__(self, out_dir, mission, model):
        self.out_dir = out_dir
        self.run = f"{mission}, {model}"
        self.written = []

    def new(self, nrows=1, sharex=False, height=4.8):
        fig = Figure(figsize=(7.5, height), layout="constrained")
        axes = fig.subplots(nrows, 1, sharex=sharex, squeeze=False)[:, 0]
        for ax in axes:
            ax.grid(True, alpha=0.4)
        return fig, axes

    def title(self, ax, what):
        # A figure title: the event labels take the space above the top axes.
        ax.figure.suptitle(f"{self.run}: {what}", fontsize=10)

    def save(self, fig, name):
        windows = [getattr(ax, "_parasim_window", None) for ax in fig.axes]
        windows = [w for w in windows if w is not None]
        if windows:
            width, vertical = windows[0]
            unit = "m of altitude" if vertical else "s"
            fig.supxlabel(f"bands: min and max over windows of {width:.3g} {unit} "
                          "(the samples are denser than the pixels)", x=0.995, ha="right",
                          fontsize=6.5, color="0.35")
        path = os.path.join(self.out_dir, name)
        try:
            fig.savefig(path, dpi=DPI)
        except OSError as e:
            raise InputError(f"{path}: cannot write: {e.strerror}") from None
        self.written.append(path)


def plot_all(columns, statuses, parachutes, events, out):
    """events: [(name, time_s)]."""
    t = columns["time_s"]
    h = columns["altitude_m"]
    # Where the payload was at each event, for the figures against altitude.
    event_altitudes = [(name, float(np.interp(te, t, h))) for name, te in events]

    def vs_altitude(key, xlabel, title, name):
        fig, (ax,) = out.new()
        legend(ax, [trace(ax, h, columns[key], vertical=True)])
        ax.set_xlabel(xlabel)
        ax.set_ylabel("altitude (m)")
        out.title(ax, f"{title} vs altitude")
        mark_events([ax], event_altitudes, vertical=True)
        out.save(fig, name)

    vs_altitude("airspeed_m_s", "airspeed (m/s)", "airspeed", "airspeed_vs_altitude.png")
    vs_altitude("load_factor_g", "load factor (g)", "load factor", "load_factor_vs_altitude.png")
    vs_altitude(
        "flight_path_deg", "flight-path angle (deg)", "flight-path angle",
        "flight_path_vs_altitude.png",
    )

    fig, (ax,) = out.new()
    legend(ax, [trace(ax, t, h)])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("altitude (m)")
    out.title(ax, "altitude vs time")
    mark_events([ax], events)
    out.save(fig, "altitude_vs_time.png")

    def per_parachute_vs_time(key, scale, ylabel, title, name):
        if not parachutes:
            return  # a ballistic run: nothing to show
        fig, (ax,) = out.new()
        handles = [trace(ax, t, columns[f"{p}.{key}"] * scale, label=p) for p in parachutes]
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        out.title(ax, title)
        legend(ax, handles)
        mark_events([ax], events)
        out.save(fig, name)

    per_parachute_vs_time(
        "riser_force_N", 1e-3, "riser force (kN)", "riser force", "riser_force_vs_time.png"
    )
    per_parachute_vs_time(
        "canopy_force_N", 1e-3, "canopy force (kN)", "canopy drag force",
        "canopy_force_vs_time.png",
    )
    per_parachute_vs_time(
        "drag_area_m2", 1.0, "drag area $C_D S$ (m$^2$)", "drag area", "drag_area_vs_time.png"
    )

    for p in parachutes:
        plot_opening(columns, statuses, p, events, out)
        plot_deployed_forces(columns, statuses, p, events, out)
        plot_canopy_attitude(columns, statuses, p, events, out)

    fig, (ax,) = out.new(height=6.0)
    ax.plot(columns["east_m"], columns["north_m"], lw=1.0, label="track")
    ax.plot(columns["east_m"][0], columns["north_m"][0], "o", label="start")
    ax.plot(columns["east_m"][-1], columns["north_m"][-1], "s", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    out.title(ax, "ground track")
    ax.legend()
    out.save(fig, "ground_track.png")

    fig, (ax_a, ax_b) = out.new(nrows=2, sharex=True, height=6.0)
    legend(ax_a, [trace(ax_a, t, columns["alpha_deg"], lw=0.8)])
    ax_a.set_ylabel("angle of attack (deg)\n180: heat shield first")
    out.title(ax_a, "payload angle of attack and sideslip")
    legend(ax_b, [trace(ax_b, t, columns["beta_deg"], lw=0.8)])
    ax_b.set_ylabel("sideslip (deg)")
    ax_b.set_xlabel("time (s)")
    mark_events([ax_a, ax_b], events)
    out.save(fig, "alpha_beta_vs_time.png")


def in_window(t, t0, t1):
    """Samples from t0 to t1, with one on each side so that lines reach the axes' edges."""
    i0 = max(int(np.searchsorted(t, t0)) - 1, 0)
    i1 = min(int(np.searchsorted(t, t1, side="right")) + 1, len(t))
    return slice(i0, i1)


def plot_opening(columns, statuses, p, events, out):
    """The opening zoomed: snatch to full inflation, riser force, canopy force and drag area."""
    t = columns["time_s"]
    window = opening_window(t, statuses[p])
    if window is None:
        return
    t0, t1, fully_open = window
    margin = max(0.05 * (t1 - t0), 0.2)
    lo, hi = t0 - margin, t1 + margin
    s = in_window(t, lo, hi)
    fig, axes = out.new(nrows=3, sharex=True, height=8.0)
    for ax, key, scale, ylabel in (
        (axes[0], "riser_force_N", 1e-3, "riser force (kN)"),
        (axes[1], "canopy_force_N", 1e-3, "canopy drag force (kN)"),
        (axes[2], "drag_area_m2", 1.0, "drag area $C_D S$ (m$^2$)"),
    ):
        y = columns[f"{p}.{key}"][s] * scale
        handles = [trace(ax, t[s], y)]
        ax.set_ylabel(ylabel)
        if key != "drag_area_m2":
            shown = (t[s] >= lo) & (t[s] <= hi)
            handles.append(mark_peak(ax, t[s][shown], y[shown], "kN"))
        legend(ax, handles)
    ax = axes[2]
    final = columns[f"{p}.drag_area_m2"][np.searchsorted(t, t1)]
    ax.annotate(
        f"{final:.1f} m$^2$ at {t1:.2f} s",
        (t1, final), xytext=(-6, -10), textcoords="offset points", ha="right", fontsize=7,
    )
    axes[2].set_xlabel("time (s)")
    axes[0].set_xlim(lo, hi)
    if fully_open:
        end = "full inflation"
    elif t1 >= t[-1]:
        end = "the end of the run, not fully inflated"
    else:
        end = "release, not fully inflated"
    out.title(axes[0], f"{p} opening, snatch at {t0:.2f} s to {end} at {t1:.2f} s")
    marks = list(events)
    if fully_open and not any(abs(te - t1) < 1e-6 for _, te in events):
        marks.append((f"{p} fully open", t1))
    mark_events(axes, marks)
    out.save(fig, f"opening_{safe_name(p)}.png")


def deployed_interval(time_s, status):
    """(first, last) time at which the parachute is inflating or open, or None if never."""
    active = (status == "inflating") | (status == "open")
    if not active.any():
        return None
    where = np.flatnonzero(active)
    return time_s[where[0]], time_s[where[-1]]


def plot_deployed_forces(columns, statuses, p, events, out):
    """One figure per parachute over the time it is deployed: the drogue's loads are an order of
    magnitude below the mains' and would be lost in the common figure."""
    t = columns["time_s"]
    interval = deployed_interval(t, statuses[p])
    fig, (ax,) = out.new()
    s = slice(None)
    if interval is not None:
        t0, t1 = interval
        margin = max(0.02 * (t1 - t0), 0.5)
        s = in_window(t, t0 - margin, t1 + margin)
    handles = [
        trace(ax, t[s], columns[f"{p}.riser_force_N"][s] * 1e-3, label="riser force"),
        trace(ax, t[s], columns[f"{p}.canopy_force_N"][s] * 1e-3, label="canopy drag force"),
    ]
    if interval is not None:
        ax.set_xlim(t0 - margin, t1 + margin)
        out.title(ax, f"{p} riser and canopy force, deployed {t0:.2f}-{t1:.2f} s")
    else:
        out.title(ax, f"{p} riser and canopy force, never deployed")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (kN)")
    legend(ax, handles)
    mark_events([ax], events)
    out.save(fig, f"forces_{safe_name(p)}_vs_time.png")


def plot_canopy_attitude(columns, statuses, p, events, out):
    """SM2: the canopy's total angle of attack, its axis from the vertical and the suspension
    forces while it is deployed."""
    if f"{p}.canopy_alpha_deg" not in columns:
        return
    t = columns["time_s"]
    interval = deployed_interval(t, statuses[p])
    if interval is None:
        return
    t0, t1 = interval
    status = statuses[p]
    active = (status == "inflating") | (status == "open")
    shown = (t >= t0) & (t <= t1) & active
    ts = t[shown]
    tilt, lean_n, lean_e = canopy_axis_angles(
        columns[f"{p}.canopy_pitch_deg"][shown], columns[f"{p}.canopy_yaw_deg"][shown]
    )
    fig, axes = out.new(nrows=4, sharex=True, height=9.5)
    legend(axes[0], [trace(axes[0], ts, columns[f"{p}.canopy_alpha_deg"][shown], lw=0.8)])
    axes[0].set_ylabel("total angle\nof attack (deg)")
    out.title(axes[0], f"{p} canopy attitude")
    legend(axes[1], [trace(axes[1], ts, tilt, lw=0.8)])
    axes[1].set_ylabel("axis tilt from\nthe vertical (deg)")
    handles = [
        trace(axes[2], ts, lean_n, label="apex towards north", lw=0.8),
        trace(axes[2], ts, lean_e, label="apex towards east", lw=0.8),
    ]
    axes[2].set_ylabel("axis lean (deg)")
    legend(axes[2], handles)
    handles = [
        trace(axes[3], ts, columns[f"{p}.riser_force_N"][shown] * 1e-3, label="riser", lw=0.8),
        trace(axes[3], ts, columns[f"{p}.bridle_force_N"][shown] * 1e-3,
              label="bridles (sum of tensions)", lw=0.8),
    ]
    axes[3].set_ylabel("force (kN)")
    axes[3].set_xlabel("time (s)")
    legend(axes[3], handles)
    axes[0].set_xlim(t0, t1)
    mark_events(axes, events)
    out.save(fig, f"canopy_{safe_name(p)}_vs_time.png")


def main(argv):
    parser = argparse.ArgumentParser(
        prog=os.path.basename(argv[0]), description="Figures of one parasim run."
    )
    parser.add_argument("csv", metavar="RUN.csv", help="time history (parasim run --out)")
    parser.add_argument("out_dir", metavar="OUT_DIR", help="folder for the PNG figures")
    parser.add_argument("--run", metavar="RUN.json", help="mission, model and events")
    parser.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")
    args = parser.parse_args(argv[1:])
    if args.quiet:
        warnings.simplefilter("ignore")
    try:
        if os.path.isdir(args.csv):
            raise InputError(f"{args.csv}: is a folder, not a CSV file")
        if not os.path.exists(args.csv):
            raise InputError(f"{args.csv}: no such file")
        columns, statuses, parachutes = read_run(args.csv)
        if args.run:
            mission, model, events = read_run_info(args.run)
        else:
            mission = os.path.splitext(os.path.basename(args.csv))[0]
            sm2 = any(f"{p}.{CANOPY_COLUMNS[0]}" in columns for p in parachutes)
            model = "SM2" if sm2 else "SM1"
            stages = {p: columns[f"{p}.stage"] for p in parachutes}
            events = [
                (name, te)
                for name, te, _ in events_from_statuses(columns["time_s"], statuses, stages)
            ]
        try:
            os.makedirs(args.out_dir, exist_ok=True)
        except OSError as e:
            raise InputError(
                f"{args.out_dir}: cannot create the output folder: {e.strerror}"
            ) from None
        out = FigureWriter(args.out_dir, mission, model)
        plot_all(columns, statuses, parachutes, events, out)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        for path in out.written:
            print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
