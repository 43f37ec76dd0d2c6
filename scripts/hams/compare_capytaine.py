#!/usr/bin/env python3
"""Depth effect at high frequency: HAMS's fixtures against Capytaine on the same cylinder.

Prints, at 0.6, 1.65 and 3.0 rad/s, the surge, heave and roll added mass (A/rho) of the HAMS
runs `lid_period` (infinite depth) and `depth20_period` (20 m), and Capytaine's for a vertical
cylinder of the same size (radius 5 m, draft 5 m, its own mesh) at both depths, with each
code's relative change from infinite depth to 20 m. At 3 rad/s kh is about 18: the depth
should change nothing there. Needs Capytaine (scripts/capytaine/requirements.txt).

usage: compare_capytaine.py [--hams crates/fdi-io/tests/data/hams]
"""
import argparse
import math
import os

import capytaine as cpt
import numpy as np
import xarray as xr

OMEGAS = [0.6, 1.65, 3.0]
DOFS = [(1, "Surge"), (3, "Heave"), (4, "Roll")]


def hams_added_mass(path):
    """{(omega rounded to 3 decimals, i): A_ii / rho} from a HAMS period file."""
    out = {}
    with open(path) as f:
        for line in f:
            p = line.split()
            if len(p) == 5 and p[1] == p[2]:
                out[(round(2.0 * math.pi / float(p[0]), 3), int(p[1]))] = float(p[3])
    return out


def capytaine_added_mass(depth):
    """{(omega, i): A_ii / rho} from Capytaine for the cylinder at `depth`."""
    mesh = cpt.mesh_vertical_cylinder(length=10.0, radius=5.0, center=(0, 0, 0),
                                      resolution=(4, 24, 12)).immersed_part()
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)))
    test = xr.Dataset(coords={"omega": OMEGAS, "radiating_dof": [n for _, n in DOFS],
                              "water_depth": [depth], "rho": [1025.0]})
    ds = cpt.BEMSolver().fill_dataset(test, body, hydrostatics=False)
    return {(w, i): float(ds.added_mass.sel(omega=w, radiating_dof=n, influenced_dof=n)
                          .squeeze()) / 1025.0
            for w in OMEGAS for i, n in DOFS}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hams", default="crates/fdi-io/tests/data/hams")
    a = ap.parse_args()
    buoy = os.path.join("Output", "Wamit_format", "Buoy.1")
    hd = hams_added_mass(os.path.join(a.hams, "lid_period", buoy))
    h20 = hams_added_mass(os.path.join(a.hams, "depth20_period", buoy))
    cd, c20 = capytaine_added_mass(np.inf), capytaine_added_mass(20.0)
    print("| omega rad/s | DOF | HAMS inf | HAMS 20 m | change | Capytaine inf | Capytaine 20 m | change |")
    print("|---|---|---|---|---|---|---|---|")
    for w in OMEGAS:
        for i, name in DOFS:
            a, b, c, d = hd[(w, i)], h20[(w, i)], cd[(w, i)], c20[(w, i)]
            print(f"| {w} | {name} | {a:.1f} | {b:.1f} | {100 * (b / a - 1):+.1f} % | {c:.1f} | "
                  f"{d:.1f} | {100 * (d / c - 1):+.1f} % |")


if __name__ == "__main__":
    main()
