#!/usr/bin/env python3
"""Runs the HAMS BEM solver (through pyHAMS, from PyPI) to make the fdi-io reader's HAMS fixtures.

HAMS writes its WAMIT-format results to `<project>/Output/Wamit_format/Buoy.1`, and what their
first column means is set in `<project>/Input/ControlFile.in` (`Output_frequency_type`: 1 deep-water
wavenumber w^2/g, 2 finite-depth wavenumber, 3 frequency in rad/s, 4 period in s, 5 wavelength in m;
the w = 0 and w = infinity rows are flagged 0 and -1 for types 1-3, -1 and 0 for types 4-5). Each
case below is one HAMS run of the same floating vertical cylinder (radius 5 m, draft 5 m, a mesh
made here), differing only in that output type, the water depth and the irregular-frequency lid;
only `Input/ControlFile.in` and `Output/Wamit_format/Buoy.1` are kept.

usage: make_data.py [--out crates/fdi-io/tests/data/hams]
"""
import argparse
import os
import shutil
import tempfile

import numpy as np
import pyhams.pyhams as ph

RADIUS, DRAFT = 5.0, 5.0
N_AROUND, N_DOWN, N_ACROSS = 24, 6, 4
# (name, Output_frequency_type, water depth in m or None for infinite, irregular-frequency lid)
CASES = [
    ("lid_period", 4, None, True),
    ("lid_frequency", 3, None, True),
    ("lid_wavenumber", 1, None, True),
    ("lid_wavelength", 5, None, True),
    ("depth20_period", 4, 20.0, True),
    ("depth20_wavenumber", 2, 20.0, True),
    ("nolid_frequency", 3, None, False),
]
# 20 frequencies, 0.15 to 3.0 rad/s: the first irregular frequency of the hull without a lid is
# near 2.2 rad/s (k a = 2.405 coth(2.405 T / a)).
W_MIN, W_STEP, N_FREQ = 0.15, 0.15, 20


def write_pnl(path, nodes, panels, title):
    """A HAMS .pnl mesh file (1-based node ids; quads and triangles)."""
    with open(path, "w") as f:
        f.write(f"    --------------{title}---------------\n\n")
        f.write("    # Number of Panels, Nodes, X-Symmetry and Y-Symmetry\n")
        f.write(f"         {len(panels)}         {len(nodes)}         0         0\n\n")
        f.write("    #Start Definition of Node Coordinates     ! node_number   x   y   z\n")
        for i, (x, y, z) in enumerate(nodes):
            f.write(f"{i + 1:>5}{x:>18.6f}{y:>18.6f}{z:>18.6f}\n")
        f.write("   #End Definition of Node Coordinates\n\n")
        f.write("   #Start Definition of Node Relations   ! panel_number  number_of_vertices"
                "   Vertex1_ID   Vertex2_ID   Vertex3_ID   (Vertex4_ID)\n")
        for i, p in enumerate(panels):
            f.write(f"{i + 1:>5}{len(p):>5}" + "".join(f"{v:>10}" for v in p) + "\n")
        f.write("   #End Definition of Node Relations\n\n")
        f.write(f"    --------------End {title}---------------\n")


def disc(nodes, z, flip):
    """Panels of a disc of RADIUS at height z (rings, then triangles at the centre), appending
    its nodes; `flip` reverses the vertex order (the normal)."""
    th = np.linspace(0.0, 2.0 * np.pi, N_AROUND + 1)[:-1]
    rings = []
    for i in range(N_ACROSS):
        r = RADIUS * (1.0 - i / N_ACROSS)
        ring = []
        for t in th:
            nodes.append((r * np.cos(t), r * np.sin(t), z))
            ring.append(len(nodes))
        rings.append(ring)
    nodes.append((0.0, 0.0, z))
    centre = len(nodes)
    panels = []
    for i in range(N_ACROSS - 1):
        for j in range(N_AROUND):
            j2 = (j + 1) % N_AROUND
            panels.append((rings[i][j], rings[i + 1][j], rings[i + 1][j2], rings[i][j2]))
    for j in range(N_AROUND):
        panels.append((rings[-1][j], centre, rings[-1][(j + 1) % N_AROUND]))
    if flip:
        panels = [tuple(reversed(p)) for p in panels]
    return panels


def hull():
    """The wetted hull: the side from the waterline down, then the bottom."""
    nodes, panels = [], []
    th = np.linspace(0.0, 2.0 * np.pi, N_AROUND + 1)[:-1]
    side = []
    for k in range(N_DOWN + 1):
        row = []
        for t in th:
            nodes.append((RADIUS * np.cos(t), RADIUS * np.sin(t), -DRAFT * k / N_DOWN))
            row.append(len(nodes))
        side.append(row)
    for k in range(N_DOWN):
        for j in range(N_AROUND):
            j2 = (j + 1) % N_AROUND
            panels.append((side[k][j], side[k + 1][j], side[k + 1][j2], side[k][j2]))
    panels += disc(nodes, -DRAFT, flip=False)
    return nodes, panels


def run_case(work, name, out_type, depth, lid):
    proj = os.path.join(work, name)
    ph.create_hams_dirs(proj)
    nodes, panels = hull()
    write_pnl(os.path.join(proj, "Input", "HullMesh.pnl"), nodes, panels, "Hull Mesh File")
    if lid:
        lid_nodes = []
        lid_panels = disc(lid_nodes, 0.0, flip=False)
        write_pnl(os.path.join(proj, "Input", "WaterplaneMesh.pnl"), lid_nodes, lid_panels,
                  "Waterplane Mesh File")
    rho = 1025.0
    volume = np.pi * RADIUS**2 * DRAFT
    mass = np.diag([rho * volume] * 3 + [rho * volume * RADIUS**2 / 4] * 2
                   + [rho * volume * RADIUS**2 / 2])
    ph.write_hydrostatic_file(projectDir=proj, cog=np.array([0.0, 0.0, -DRAFT / 2]), mass=mass,
                              dampingLin=np.zeros((6, 6)), dampingQuad=np.zeros((6, 6)),
                              kHydro=np.zeros((6, 6)), kExt=np.zeros((6, 6)))
    # pyHAMS writes the depth negated; HAMS takes a depth <= 0 as infinite.
    ph.write_control_file(projectDir=proj, waterDepth=100.0 if depth is None else -depth,
                          incFLim=1, iFType=3, oFType=out_type, numFreqs=-N_FREQ,
                          minFreq=W_MIN, dFreq=W_STEP, numHeadings=1, headingList=[0.0],
                          irr=1 if lid else 0, numThreads=1)
    ph.run_hams(proj)
    return proj


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="crates/fdi-io/tests/data/hams")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    with tempfile.TemporaryDirectory(prefix="fdi-hams-") as work:
        for name, out_type, depth, lid in CASES:
            proj = run_case(work, name, out_type, depth, lid)
            for rel in [("Input", "ControlFile.in"), ("Output", "Wamit_format", "Buoy.1")]:
                dest = os.path.join(out, name, *rel)
                os.makedirs(os.path.dirname(dest), exist_ok=True)
                shutil.copyfile(os.path.join(proj, *rel), dest)
            print(f"{name}: Output_frequency_type {out_type}, depth "
                  f"{'infinite' if depth is None else depth}, lid {lid}")


if __name__ == "__main__":
    main()
