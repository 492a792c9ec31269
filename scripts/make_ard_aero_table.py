#!/usr/bin/env python3
"""Write config/aero/ard_capsule.csv: a SYNTHETIC subsonic aerodynamic table for the ARD capsule.

No ARD or Apollo subsonic C_M(alpha)/C_Mq table is public in a readable form (ARD.md, "Payload
aerodynamics"), so this script builds one from a few smooth functions fitted to published numbers.
Run it with plain python3 (standard library only); the output is byte-for-byte reproducible.

    python3 scripts/make_ard_aero_table.py [--output PATH]

Conventions (docs/tables-format.md, MODEL.md "Frames and conventions"):
  - body axes: x from the heat shield towards the apex, z down; coefficients at the reference CG on
    the axis (z_ref = 0), normalised by S = pi d^2 / 4 and d;
  - alpha = atan2(w, u) in degrees; the capsule flying heat shield first sits near 180 deg;
  - rate derivatives multiply q d / V (not q d / 2V);
  - wind axes: CL = CX sin(alpha) - CZ cos(alpha), CD = -CX cos(alpha) - CZ sin(alpha).

Rows: alpha from 90 to 270 deg every 2.5 deg. With eps = alpha - 180 deg:
  CX(eps)  = CX0 - 0.60 sin^2(eps)   even; axial force, falling from about 0.92 at eps = 0 to about
                                     0.32 at |eps| = 90 deg (flow along the capsule's side).
  CZ(eps)  = -KZ sin(eps)            odd.
  CM(eps)  = -KM sin(eps)            odd, statically stable about 180 deg at the reference CG
                                     (dCM/dalpha < 0); |CM| <= KM ~ 0.16, within the about +-0.15
                                     of the paper's wind-tunnel figures.
  CMq(eps) = +0.04 for |eps| <= 20 deg (mildly dynamically unstable near trim, as blunt capsules
             are at subsonic speed), -0.25 for |eps| >= 45 deg, joined by a smoothstep
             3t^2 - 2t^3 in t = (|eps| - 20) / 25; even.
  CXq = CZq = 0; Clp = -0.01 (light roll damping; no published value).
The half above 180 deg mirrors the half below exactly (sign applied to sin|eps|).

Fit (closed form, to the published Apollo trim point at Mach 0.40 in ARD.md: alpha_trim =
167.17 deg, CL = 0.2440, CD = 0.8531):
  1. the body coefficients at that angle follow from the wind-axis ones (the rotation above is its
     own inverse): CX_t = CL sin(a) - CD cos(a), CZ_t = -CL cos(a) - CD sin(a);
  2. CX0 = CX_t + 0.60 sin^2(eps_t) and KZ = -CZ_t / sin(eps_t), so that the table reproduces CL, CD
     there (up to the linear interpolation between rows);
  3. KM = -0.04 CX_t / sin(eps_t), so that the Apollo-analogue CG offset of +0.04 d in body z
     (ARD.md, "Vehicle") trims at 167.17 deg: C_M(cg) = C_M(ref) - C_X (z_cg - z_ref) = 0.
The result is close to the round numbers CX0 = 0.90, KZ = 0.20, KM = 0.156. One table serves all
Mach numbers; the Mach 0.70 and 1.10 trim points (164.53 deg, CL 0.2637, CD 0.9852; 154.76 deg, CL
0.4954, CD 1.1684) are not reproduced (the parachute phase starts near Mach 0.5-0.7 and slows
quickly). The script prints what the table gives at each published point.
"""

import argparse
import math
import os

ALPHA_TRIM_DEG = 167.17  # ARD.md, Apollo, Mach 0.40
CL_TRIM = 0.2440
CD_TRIM = 0.8531
Z_CG_OFFSET_D = 0.04  # ARD.md: lateral CG offset about 0.04 d (Apollo analogue)
CX_FALL = 0.60  # CX(0) - CX(+-90 deg)
CMQ_NEAR, CMQ_FAR = 0.04, -0.25
CMQ_BLEND_START_DEG, CMQ_BLEND_END_DEG = 20.0, 45.0
CLP = -0.01
ALPHA_MIN_DEG, ALPHA_MAX_DEG, ALPHA_STEP_DEG = 90.0, 270.0, 2.5

PUBLISHED_TRIM = [  # (Mach, alpha_trim deg, CL, CD), ARD.md
    (0.40, 167.17, 0.2440, 0.8531),
    (0.70, 164.53, 0.2637, 0.9852),
    (1.10, 154.76, 0.4954, 1.1684),
]


def fit():
    """CX0, KZ, KM from the Mach 0.40 trim point (docstring, steps 1-3)."""
    a = math.radians(ALPHA_TRIM_DEG)
    s_eps = math.sin(a - math.pi)
    cx_t = CL_TRIM * math.sin(a) - CD_TRIM * math.cos(a)
    cz_t = -CL_TRIM * math.cos(a) - CD_TRIM * math.sin(a)
    cx0 = cx_t + CX_FALL * s_eps**2
    kz = -cz_t / s_eps
    km = -Z_CG_OFFSET_D * cx_t / s_eps
    return cx0, kz, km


def smoothstep(t):
    t = min(max(t, 0.0), 1.0)
    return t * t * (3.0 - 2.0 * t)


def coefficients(eps_deg, cx0, kz, km):
    """(CX, CZ, CM, CXq, CZq, CMq, Clp) at eps = alpha - 180 deg."""
    sign = -1.0 if eps_deg < 0 else 1.0
    s_abs = math.sin(math.radians(abs(eps_deg)))  # odd terms: sign * sin|eps|, mirror exact
    cx = cx0 - CX_FALL * s_abs**2
    cz = -kz * sign * s_abs
    cm = -km * sign * s_abs
    t = (abs(eps_deg) - CMQ_BLEND_START_DEG) / (CMQ_BLEND_END_DEG - CMQ_BLEND_START_DEG)
    cmq = CMQ_NEAR + (CMQ_FAR - CMQ_NEAR) * smoothstep(t)
    return (cx, cz, cm, 0.0, 0.0, cmq, CLP)


def rows(cx0, kz, km):
    n = int(round((ALPHA_MAX_DEG - ALPHA_MIN_DEG) / ALPHA_STEP_DEG))
    out = []
    for i in range(n + 1):
        alpha = ALPHA_MIN_DEG + i * ALPHA_STEP_DEG  # exact: multiples of 2.5
        out.append((alpha,) + coefficients(alpha - 180.0, cx0, kz, km))
    return out


def fmt(x):
    return "%.6f" % (round(x, 6) + 0.0)  # + 0.0 turns -0.0 into 0.0


def interpolate(table, alpha_deg):
    """Piecewise linear in alpha, as physics::AeroTable does."""
    for lo, hi in zip(table, table[1:]):
        if lo[0] <= alpha_deg <= hi[0]:
            t = (alpha_deg - lo[0]) / (hi[0] - lo[0])
            return tuple(a + t * (b - a) for a, b in zip(lo[1:], hi[1:]))
    raise ValueError("alpha outside the table")


def wind_axes(alpha_deg, cx, cz):
    a = math.radians(alpha_deg)
    return cx * math.sin(a) - cz * math.cos(a), -cx * math.cos(a) - cz * math.sin(a)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_out = os.path.join(here, "..", "config", "aero", "ard_capsule.csv")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default=default_out, help="CSV file to write")
    args = parser.parse_args()

    cx0, kz, km = fit()
    table = rows(cx0, kz, km)
    # Round as written, so that the printed checks are those of the file.
    table = [tuple(float(fmt(v)) for v in r) for r in table]

    header = [
        "SYNTHETIC subsonic aerodynamic table of the ARD capsule (70 % Apollo shape). Not measured data.",
        "Fitted to the published Apollo trim point at Mach 0.40 (ARD.md): alpha_trim 167.17 deg,",
        "CL 0.2440, CD 0.8531, trimming there with a CG offset of +0.04 d in body z.",
        "Generated by scripts/make_ard_aero_table.py (see its docstring); do not edit by hand.",
        "CX = %.6f - %.2f sin^2(eps), CZ = -%.6f sin(eps), CM = -%.6f sin(eps), eps = alpha - 180 deg;"
        % (cx0, CX_FALL, kz, km),
        "CMq = %+.2f for |eps| <= %g deg, %+.2f for |eps| >= %g deg (smoothstep between); CXq = CZq = 0;"
        " Clp = %.2f." % (CMQ_NEAR, CMQ_BLEND_START_DEG, CMQ_FAR, CMQ_BLEND_END_DEG, CLP),
        "Body axes at the reference CG on the axis (x from heat shield to apex, z down); S = pi d^2/4,"
        " length d.",
        "alpha_deg = atan2(w, u) in [0, 360) deg, heat shield first near 180 deg. Rate derivatives"
        " multiply q d / V (not q d / 2V).",
    ]
    lines = ["# " + h for h in header]
    lines.append("alpha_deg,CX,CZ,CM,CXq,CZq,CMq,Clp")
    for r in table:
        lines.append(",".join(["%.1f" % r[0]] + [fmt(v) for v in r[1:]]))
    with open(args.output, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(lines) + "\n")

    print("wrote %s (%d rows)" % (os.path.normpath(args.output), len(table)))
    print("fit: CX0 = %.6f, KZ = %.6f, KM = %.6f" % (cx0, kz, km))
    for mach, alpha, cl_pub, cd_pub in PUBLISHED_TRIM:
        c = interpolate(table, alpha)
        cl, cd = wind_axes(alpha, c[0], c[1])
        cm_cg = c[2] - c[0] * Z_CG_OFFSET_D
        print(
            "Mach %.2f alpha %.2f deg: table CL %.4f CD %.4f (published %.4f, %.4f);"
            " CM at z_cg = +0.04 d: %+.5f" % (mach, alpha, cl, cd, cl_pub, cd_pub, cm_cg)
        )


if __name__ == "__main__":
    main()
