#!/usr/bin/env python3
"""Write the default canopy tables config/aero/drogue_conical_ribbon.csv and config/aero/main_slotted.csv.

The published parachute data this is based on are graphs (C_T, C_N, C_m versus angle of attack for
ribbon and ringslot canopies in T. W. Knacke, "Parachute Recovery Systems Design Manual", chapter 5,
and E. G. Ewing, H. W. Bixby, T. W. Knacke, "Recovery Systems Design Guide"); no digitised table
was available for this project. So the tables are built from a few smooth functions whose
parameters are typical published values where such a value exists ([P]) and estimates otherwise
([E]). Run with plain python3 (standard library only); the output is byte-for-byte reproducible.

    python3 scripts/make_canopy_aero_tables.py [--output-dir DIR]

Conventions (docs/tables-format.md, "Aerodynamic table of a canopy"; server/physics/canopy_aero.h):
  - canopy frame C, x from the apex towards the suspension-line confluence (direction of travel in
    stable descent); total angle of attack alpha = acos(u / V) in [0, 180] deg;
  - force q S0 (-C_T, -C_N sin phi, -C_N cos phi); C_N > 0 opposes the cross-flow;
  - moment q S0 D0 C_m, positive C_m increases alpha (stable: dC_m/dalpha < 0 at 0);
  - C_mq multiplies omega D0 / V (not omega D0 / 2V); S0, D0 nominal area and diameter.

Shape, a in [0, 180] deg every 5 deg:
  C_T(a)  = C_T0 cos^2 a            for a <= 90 deg: the drag C_D0 = C_T0 at a = 0, falling to no
                                    axial force with the flow broadside;
          = -K_rev C_T0 cos^2 a     for a > 90 deg: flow onto the convex (apex) side, force along
                                    +x (still opposing travel), weaker by K_rev.
  C_N(a)  = C_N90 sin a             zero on the axis, largest broadside.
  C_m(a)  = -K_m sin a              K_m = -dC_m/dalpha at 0 (per rad). One stable equilibrium at 0
                                    and an unstable one at 180 deg (a canopy flying apex first turns
                                    over). The form -K sin a cos a would wrongly make 180 deg stable.
  C_mq(a) = C_mq0                   constant.
"""

import argparse
import math
import os
import textwrap

ALPHA_STEP_DEG = 5.0

# Each canopy: parameters with their basis. "[P]": a published value or range; "[E]": estimate.
CANOPIES = [
    {
        "file": "drogue_conical_ribbon.csv",
        "title": "Conical ribbon drogue: default canopy aerodynamic table (SM2). Not measured data.",
        "ct0": 0.53,
        "ct0_basis": "[P] C_T0 = C_D0 = 0.53, in the published range 0.50-0.55 on S0 for conical"
        " ribbon canopies (Knacke, Parachute Recovery Systems Design Manual, Table 5-2); the value"
        " within the range is a choice [E]",
        "dcm_per_deg": -0.005,
        "dcm_basis": "[E] dC_m/dalpha = -0.005 /deg at 0, within the -0.003 to -0.006 /deg typical"
        " of stable ribbon canopies; ribbon canopies are published as stable, oscillation about"
        " 0 to +-3 deg (same table), which is the qualitative basis [P]",
        "cn90": 0.30,
        "k_rev": 0.5,
        "cmq": -0.10,
    },
    {
        "file": "main_slotted.csv",
        "title": "Slotted (ringslot) main: default canopy aerodynamic table (SM2). Not measured data.",
        "ct0": 0.60,
        "ct0_basis": "[P] C_T0 = C_D0 = 0.60, in the published range 0.56-0.65 on S0 for ringslot"
        " canopies (Knacke, Parachute Recovery Systems Design Manual, Table 5-2); the value within"
        " the range is a choice [E]",
        "dcm_per_deg": -0.003,
        "dcm_basis": "[E] dC_m/dalpha = -0.003 /deg at 0, less stable than the ribbon drogue, in"
        " line with the larger published oscillation of ringslot canopies (about 0 to +-5 deg, same"
        " table) [P, qualitative]",
        "cn90": 0.35,
        "k_rev": 0.5,
        "cmq": -0.10,
    },
]

COMMON_BASIS = [
    "C_N90 (C_N at 90 deg) [E]: order of magnitude of the broadside force of a porous cup; no"
    " published value used.",
    "K_rev = 0.5 [E]: the convex (apex-first) side gives about half the axial force of the"
    " concave side; no published value used.",
    "C_mq = -0.10 [E], constant: light damping per omega D0 / V; no published value used. Most"
    " damping of a parachute-payload system comes from the riser lever arm, not from this term.",
]


def coefficients(p, alpha_deg):
    a = math.radians(alpha_deg)
    c2 = math.cos(a) ** 2
    ct = p["ct0"] * c2 if alpha_deg <= 90.0 else -p["k_rev"] * p["ct0"] * c2
    km = -p["dcm_per_deg"] * 180.0 / math.pi  # per rad, positive
    return (ct, p["cn90"] * math.sin(a), -km * math.sin(a), p["cmq"])


def fmt(x):
    return "%.6f" % (round(x, 6) + 0.0)  # + 0.0 turns -0.0 into 0.0


def table(p):
    n = int(round(180.0 / ALPHA_STEP_DEG))
    return [(i * ALPHA_STEP_DEG,) + coefficients(p, i * ALPHA_STEP_DEG) for i in range(n + 1)]


def write(p, path):
    rows = [tuple(float(fmt(v)) for v in r) for r in table(p)]  # checks below are of the file
    km = -p["dcm_per_deg"] * 180.0 / math.pi
    header = [
        p["title"],
        "Generated by scripts/make_canopy_aero_tables.py (see its docstring); do not edit by hand.",
        "Shape: CT = %.2f cos^2(a) for a <= 90 deg, -%.2f * %.2f cos^2(a) above; CN = %.2f sin(a);"
        % (p["ct0"], p["k_rev"], p["ct0"], p["cn90"]),
        "       CM = -%.6f sin(a) (dCM/dalpha = %.3f /deg at 0); CMq = %.2f." % (km, p["dcm_per_deg"], p["cmq"]),
        "Basis ([P] published, [E] estimate):",
    ]
    for basis in [p["ct0_basis"] + ".", p["dcm_basis"] + "."] + COMMON_BASIS:
        header += textwrap.wrap(basis, width=96, initial_indent="  ", subsequent_indent="    ")
    header += [
        "Sources: T. W. Knacke, Parachute Recovery Systems Design Manual, chapter 5; E. G. Ewing,",
        "H. W. Bixby, T. W. Knacke, Recovery Systems Design Guide. Their C_T, C_N, C_m graphs were not",
        "digitised for this table: only the ranges above are taken from them.",
        "Canopy frame C: x from apex to confluence point; alpha_deg = acos(u/V) in [0, 180].",
        "Force q S0 (-CT, -CN sin phi, -CN cos phi), moment q S0 D0 CM (positive increases alpha);",
        "CMq multiplies omega D0 / V (not omega D0 / 2V). S0, D0: nominal area and diameter.",
    ]
    lines = ["# " + h for h in header]
    lines.append("alpha_deg,CT,CN,CM,CMq")
    for r in rows:
        lines.append(",".join(["%.1f" % r[0]] + [fmt(v) for v in r[1:]]))
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    slope = (rows[1][3] - rows[0][3]) / (rows[1][0] - rows[0][0])
    print(
        "wrote %s (%d rows): CT0 %.3f, dCM/dalpha over the first row %.5f /deg, CM(0) %.1f"
        % (os.path.normpath(path), len(rows), rows[0][1], slope, rows[0][3])
    )


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--output-dir", default=os.path.join(here, "..", "config", "aero"), help="folder to write to"
    )
    args = parser.parse_args()
    for p in CANOPIES:
        write(p, os.path.join(args.output_dir, p["file"]))


if __name__ == "__main__":
    main()
