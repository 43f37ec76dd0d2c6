#!/usr/bin/env python3
"""Generate fdi's demo dataset and Capytaine reader fixtures with the Capytaine BEM solver.

Usage (from the repository root or anywhere):

    /work/venv/bin/python scripts/capytaine/make_data.py [--only demo|fixtures|dirty] [--plot DIR]
    /work/venv/bin/python scripts/capytaine/make_data.py --only speed [--out DIR]

Outputs (see scripts/capytaine/README.md for what each file is):

    crates/fdi-cli/demo/demo.nc                        ship-like hull, 6 DOFs, omega 0 / inf + 53 freqs
    crates/fdi-io/tests/data/capytaine/sphere_nc3.nc   floating sphere, NetCDF-3 (scipy engine)
    crates/fdi-io/tests/data/capytaine/sphere_nc4.nc   the same run, NetCDF-4/HDF5 (netCDF4 engine)
    crates/fdi-io/tests/data/capytaine/sphere.1        the same run, Capytaine's WAMIT .1 exporter
    crates/fdi-io/tests/data/capytaine/two_bodies.nc   sphere + vertical cylinder, 12 DOFs
    crates/fdi-io/tests/data/capytaine/finite_depth.nc sphere in 6 m of water, omega = inf, no omega = 0
    crates/fdi-io/tests/data/capytaine/period_dim.nc   test matrix over `period` (main dimension `period`)
    crates/fdi-io/tests/data/capytaine/with_nan.nc     finite depth, omega = 0.1 failed in Capytaine -> NaN
    crates/fdi-io/tests/data/capytaine/nolid_barge.nc  80 x 20 x 5 m barge without lid (irregular freqs)
    crates/fdi-io/tests/data/capytaine/wec_array.nc    three floating cylinders (WEC array), 18 DOFs,
                                                       36 freqs, no omega = 0 / inf (A_inf estimated)
    tests/data/dirty/nolid_cylinder.nc, lid_cylinder.nc  cylinder without / with lid (irregular freqs)
    tests/data/dirty/two_body_wec.nc                   float + spar, 12 DOFs, no omega = inf, gap resonances
    tests/data/dirty/axisymmetric_float.nc             yaw and symmetry-forbidden couplings = noise
    tests/data/dirty/coarse_gap.nc                     demo hull, 14 freqs with a gap 0.5 -> 1.2 rad/s
(`--only dirty`: run with OMP_NUM_THREADS=1; tests/data/dirty/README.md has the measured quirks)
`--only speed` writes DIR/two_body_wec_260.nc (default DIR speed-data, not committed): the
two-body device at 260 frequencies over its band, the 12-DOF file of the speed measurements
(benches/README.md).

Every file is written with Capytaine's own `cpt.export_dataset` (or `export_to_wamit`), the
engine being chosen through xarray's `netcdf_engine_order` option exactly as xarray would choose
it for a user who has (NetCDF-4) or has not (NetCDF-3) the netCDF4 library installed.

Determinism: the BEM results depend only on the inputs below and the pinned package versions;
the two timestamp attributes Capytaine puts in every file (`start_of_computation`,
`creation_of_dataset`) are overwritten with the fixed value FIXED_TIMESTAMP so that a rerun
gives byte-identical files. Capytaine's finite-depth Green function draws random numbers
(capytaine.tools.prony_decomposition.RNG, unseeded: finite-depth results differ by ~1e-3 between
runs); `solve` reseeds that generator with PRONY_SEED before each run.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("CAPYTAINE_PROGRESS_BAR", "False")

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

import capytaine as cpt  # noqa: E402
import capytaine.tools.prony_decomposition as prony_decomposition  # noqa: E402
from capytaine.io.wamit import export_to_wamit  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DEMO_DIR = REPO / "crates" / "fdi-cli" / "demo"
FIXTURE_DIR = REPO / "crates" / "fdi-io" / "tests" / "data" / "capytaine"
DIRTY_DIR = REPO / "tests" / "data" / "dirty"

RHO = 1025.0  # kg/m^3
G = 9.81  # m/s^2
FIXED_TIMESTAMP = "2026-12-13T00:00:00"
PRONY_SEED = 20261213
DOF_NAMES = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]

LOG = logging.getLogger("make_data")


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------

def fix_timestamps(ds: xr.Dataset) -> xr.Dataset:
    """Replace Capytaine's wall-clock timestamps by a constant (reproducible files)."""
    ds = ds.copy()
    for key in ("start_of_computation", "creation_of_dataset"):
        if key in ds.attrs:
            ds.attrs[key] = FIXED_TIMESTAMP
    return ds


def write_netcdf(ds: xr.Dataset, path: Path, kind: str) -> None:
    """Write `ds` with Capytaine's `export_dataset`.

    kind = "nc3": xarray picks the scipy engine, as for a user without netCDF4/h5netcdf
                  (NetCDF-3 64-bit offset, magic b"CDF\\x02").
    kind = "nc4": xarray picks the netCDF4 engine, its default when installed (NetCDF-4/HDF5).
    """
    order = {"nc3": ["scipy", "netcdf4", "h5netcdf"], "nc4": ["netcdf4", "h5netcdf", "scipy"]}[kind]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    if tmp.exists():
        tmp.unlink()
    with xr.set_options(netcdf_engine_order=order):
        cpt.export_dataset(str(tmp), fix_timestamps(ds), format="netcdf")
    magic = tmp.read_bytes()[:4]
    expected = {"nc3": b"CDF\x02", "nc4": b"\x89HDF"}[kind]
    if magic != expected:
        raise RuntimeError(f"{path}: expected magic {expected!r}, got {magic!r}")
    tmp.replace(path)
    shown = path.resolve().relative_to(REPO) if path.resolve().is_relative_to(REPO) else path
    print(f"wrote {shown} ({path.stat().st_size} bytes, {kind})")


# --------------------------------------------------------------------------------------------
# Solving
# --------------------------------------------------------------------------------------------

def solve(body, coords: dict, label: str) -> xr.Dataset:
    """Radiation problems for all DOFs of `body` over the test matrix `coords` (direct method)."""
    test_matrix = xr.Dataset(coords={**coords, "radiating_dof": list(body.dofs)})
    solver = cpt.BEMSolver(method="direct")
    prony_decomposition.RNG = np.random.default_rng(PRONY_SEED)  # finite depth: reproducible
    t0 = time.perf_counter()
    ds = solver.fill_dataset(test_matrix, body)
    print(f"[{label}] {body.mesh_including_lid.nb_faces} panels (hull {body.mesh.nb_faces}), "
          f"{len(body.dofs)} DOFs, solved in {time.perf_counter() - t0:.1f} s")
    return ds


def rigid_body(mesh, *, name, rotation_center, center_of_mass=None, lid=True, lid_radius=None):
    """A FloatingBody with the six rigid-body DOFs and (optionally) a lid on z = 0."""
    lid_mesh = mesh.generate_lid(z=0.0, faces_max_radius=lid_radius) if lid else None
    kwargs = {}
    if center_of_mass is not None:
        volume = cpt.FloatingBody(mesh=mesh).volume
        kwargs = {"center_of_mass": center_of_mass, "mass": RHO * volume}
    return cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh,
                            dofs=cpt.rigid_body_dofs(rotation_center=rotation_center),
                            name=name, **kwargs)


# --------------------------------------------------------------------------------------------
# Demo: asymmetric Wigley-type hull
# --------------------------------------------------------------------------------------------

DEMO_L, DEMO_B, DEMO_T = 120.0, 20.0, 7.5  # m
DEMO_ASYM = 0.3  # waterline factor (1 - c xi): fuller stern
DEMO_NX, DEMO_NZ = 80, 12  # panels along the length and along the half girth (half hull)
DEMO_LID_RADIUS = 1.0  # m, max panel radius on the lid
DEMO_OMEGAS = np.round(np.arange(0.10, 2.70 + 1e-9, 0.05), 10)  # rad/s, 53 finite frequencies
DEMO_ZG = -1.0  # m, vertical centre of gravity (below the waterline)


def _demo_waterline_max():
    c = DEMO_ASYM
    xi_m = (2.0 - np.sqrt(4.0 + 12.0 * c * c)) / (6.0 * c)  # stationary point of (1-xi^2)(1-c xi)
    return xi_m, (1.0 - xi_m ** 2) * (1.0 - c * xi_m)


def demo_half_breadth(xi, zeta):
    """Half-breadth y(x, z) of the demo hull; xi = 2x/L in [-1, 1] (bow at +1), zeta = z/T in [-1, 0].

    y = (B/2) (1 - xi^2) (1 - c xi) / N * (1 - |zeta|^q(xi)),  q = 2.5 - 0.5 xi, c = 0.3,
    N normalising the maximum breadth to B. It is a Wigley hull with a waterline that is fuller
    aft (maximum breadth at xi = -0.14) and sections that are U-shaped aft (q = 3) and V-shaped
    forward (q = 2): fore-aft asymmetric, so heave-pitch couplings do not vanish.
    """
    _, norm = _demo_waterline_max()
    q = 2.5 - 0.5 * xi
    return 0.5 * DEMO_B * (1.0 - xi ** 2) * (1.0 - DEMO_ASYM * xi) / norm * (1.0 - np.abs(zeta) ** q)


def demo_half_mesh(nx=DEMO_NX, nz=DEMO_NZ) -> cpt.Mesh:
    """Starboard half (y >= 0) of the demo hull as quadrilateral panels.

    x uniform; the vertical nodes are equally spaced in girth at the widest section so that the
    panels are of nearly uniform size.
    """
    xi = np.linspace(-1.0, 1.0, nx + 1)
    xi_m, _ = _demo_waterline_max()
    zz = np.linspace(-1.0, 0.0, 4001)
    y = demo_half_breadth(np.full_like(zz, xi_m), zz)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(y), np.diff(zz * DEMO_T)))])
    zeta = np.interp(np.linspace(0.0, s[-1], nz + 1), s, zz)
    zeta[0], zeta[-1] = -1.0, 0.0
    X, Z = np.meshgrid(xi, zeta, indexing="ij")
    Y = demo_half_breadth(X, Z)
    vertices = np.stack([X * DEMO_L / 2, Y, Z * DEMO_T], axis=-1).reshape(-1, 3)

    def idx(i, j):
        return i * (nz + 1) + j

    faces = [[idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)]
             for i in range(nx) for j in range(nz)]
    return cpt.Mesh(vertices, faces, name="demo_hull_half")


def demo_body(nx=DEMO_NX, nz=DEMO_NZ, lid_radius=DEMO_LID_RADIUS) -> cpt.FloatingBody:
    mesh = cpt.ReflectionSymmetricMesh(demo_half_mesh(nx, nz), plane="xOz", name="demo_hull")
    x_b = cpt.FloatingBody(mesh=mesh).center_of_buoyancy[0]
    return rigid_body(mesh, name="ship", rotation_center=(0.0, 0.0, 0.0),
                      center_of_mass=(x_b, 0.0, DEMO_ZG), lid_radius=lid_radius)


def make_demo(plot_dir: Path | None) -> None:
    body = demo_body()
    omegas = np.concatenate([[0.0], DEMO_OMEGAS, [np.inf]])
    lam_min = body.minimal_computable_wavelength
    print(f"[demo] max panel radius {lam_min / 8:.3f} m -> resolved up to omega "
          f"{np.sqrt(2 * np.pi * G / lam_min):.3f} rad/s; computing up to {DEMO_OMEGAS.max()}")
    ds = solve(body, {"omega": omegas, "water_depth": [np.inf], "rho": [RHO], "g": [G]}, "demo")
    check_physical(ds, "demo")
    print_demo_table(ds)
    if plot_dir is not None:
        plot_couplings(ds, plot_dir / "demo_couplings.png", "demo")
    write_netcdf(ds, DEMO_DIR / "demo.nc", "nc3")


# --------------------------------------------------------------------------------------------
# Fixtures
# --------------------------------------------------------------------------------------------

SPHERE_OMEGAS = [0.0, 0.5, 1.0, 1.5, 2.0, 3.0, np.inf]


def sphere_body(name="sphere", center=(0.0, 0.0, 0.0), radius=1.0, resolution=(16, 16)):
    mesh = cpt.mesh_sphere(radius=radius, center=center, resolution=resolution).immersed_part()
    return rigid_body(mesh, name=name, rotation_center=center,
                      center_of_mass=(center[0], center[1], -0.2 * radius))


def cylinder_body(name, center, radius, draft):
    mesh = cpt.mesh_vertical_cylinder(length=2.0 * draft, radius=radius, center=center,
                                      resolution=(4, 16, 8)).immersed_part()
    return rigid_body(mesh, name=name, rotation_center=center,
                      center_of_mass=(center[0], center[1], -0.3 * draft))


def make_fixtures(plot_dir: Path | None) -> None:
    FIXTURE_DIR.mkdir(parents=True, exist_ok=True)

    # 1. One floating sphere, infinite depth, omega = 0 and inf: three formats of the same run.
    sphere = sphere_body()
    ds = solve(sphere, {"omega": SPHERE_OMEGAS, "water_depth": [np.inf], "rho": [RHO], "g": [G]},
               "sphere")
    check_physical(ds, "sphere")
    write_netcdf(ds, FIXTURE_DIR / "sphere_nc3.nc", "nc3")
    write_netcdf(ds, FIXTURE_DIR / "sphere_nc4.nc", "nc4")
    export_to_wamit(ds, str(FIXTURE_DIR / "sphere"), exports=("1",))
    print(f"wrote {(FIXTURE_DIR / 'sphere.1').relative_to(REPO)} (Capytaine export_to_wamit)")

    # 3. Two bodies: a sphere and a vertical cylinder side by side, 12 DOFs "<body>__<Dof>".
    two = cpt.Multibody([sphere_body(name="sphere_1", center=(-3.0, 0.0, 0.0)),
                         cylinder_body("cylinder_2", center=(3.0, 0.0, 0.0), radius=0.75, draft=1.5)],
                        name="two_bodies")
    ds2 = solve(two, {"omega": [0.5, 1.0, 1.5, 2.0, 2.5], "water_depth": [np.inf],
                      "rho": [RHO], "g": [G]}, "two_bodies")
    check_physical(ds2, "two_bodies")
    write_netcdf(ds2, FIXTURE_DIR / "two_bodies.nc", "nc3")

    # 4. Finite depth (6 m): omega = 0 is refused by Capytaine there; omega = inf is accepted.
    ds3 = solve(sphere, {"omega": [0.5, 1.0, 1.5, 2.0, 3.0, np.inf], "water_depth": [6.0],
                         "rho": [RHO], "g": [G]}, "finite_depth")
    check_physical(ds3, "finite_depth")
    write_netcdf(ds3, FIXTURE_DIR / "finite_depth.nc", "nc3")

    # 4b. with_nan.nc: a genuine failed solve. In finite depth Capytaine's Green function refuses
    #     kh < 0.1 (NotImplementedError); solve_all catches it per problem and assemble_dataset
    #     writes NaN for every coefficient of that frequency. Not post-processed.
    ds_nan = solve(sphere, {"omega": [0.1, 0.5, 1.0, 1.5, 2.0, 3.0], "water_depth": [6.0],
                            "rho": [RHO], "g": [G]}, "with_nan")
    failed = np.isnan(ds_nan["added_mass"].values).all(axis=(1, 2))
    if ds_nan["added_mass"].dims[0] != "omega" or not failed[0] or failed[1:].any():
        raise RuntimeError("with_nan: expected exactly the first frequency (omega = 0.1) to fail")
    write_netcdf(ds_nan, FIXTURE_DIR / "with_nan.nc", "nc3")

    # 5. Test matrix over `period`: main dimension `period` (ascending period = descending omega),
    #    period = 0 (omega = inf) and period = inf (omega = 0) included.
    ds4 = solve(sphere, {"period": [0.0, 2.0, 3.0, 5.0, 8.0, np.inf], "water_depth": [np.inf],
                         "rho": [RHO], "g": [G]}, "period_dim")
    check_physical(ds4, "period_dim")
    write_netcdf(ds4, FIXTURE_DIR / "period_dim.nc", "nc3")

    # 6. Box barge 80 x 20 x 5 m WITHOUT lid, coarse mesh: irregular-frequency spikes.
    barge_mesh = cpt.mesh_parallelepiped(size=(80.0, 20.0, 5.0), center=(0.0, 0.0, -2.5),
                                         resolution=(16, 6, 2), missing_sides={"top"},
                                         name="barge").immersed_part()
    barge = rigid_body(barge_mesh, name="barge", rotation_center=(0.0, 0.0, 0.0),
                       center_of_mass=(0.0, 0.0, -1.0), lid=False)
    print(f"[nolid_barge] first irregular frequency estimate "
          f"{barge.first_irregular_frequency_estimate(g=G):.3f} rad/s")
    omegas = np.round(np.arange(0.80, 2.20 + 1e-9, 0.04), 10)
    ds5 = solve(barge, {"omega": omegas, "water_depth": [np.inf], "rho": [RHO], "g": [G]},
                "nolid_barge")
    write_netcdf(ds5, FIXTURE_DIR / "nolid_barge.nc", "nc3")
    report_negative_damping(ds5, "nolid_barge")
    if plot_dir is not None:
        plot_couplings(ds5, plot_dir / "nolid_barge.png", "nolid_barge",
                       pairs=[("Heave", "Heave"), ("Roll", "Roll"), ("Pitch", "Pitch"),
                              ("Sway", "Sway")])

    # 7. A wave-energy array: three floating cylinders (radius 2 m, draft 3 m) on a triangle of
    #    8 m sides, each with its own six DOFs about (x, y, -1 m); 36 frequencies and no
    #    omega = inf, so that fdi estimates A_inf for all 18 x 18 couplings.
    array = cpt.Multibody([wec_cylinder(f"wec_{k + 1}", c)
                           for k, c in enumerate([(0.0, 0.0), (8.0, 0.0), (4.0, 6.9)])],
                          name="wec_array")
    ds6 = solve(array, {"omega": np.linspace(0.2, 3.0, 36), "water_depth": [np.inf],
                        "rho": [RHO], "g": [G]}, "wec_array")
    check_physical(ds6, "wec_array")
    write_netcdf(ds6, FIXTURE_DIR / "wec_array.nc", "nc3")


def wec_cylinder(name, xy, radius=2.0, draft=3.0):
    """A floating vertical cylinder with a lid, its DOFs about (x, y, -1 m)."""
    center = (xy[0], xy[1], 0.0)
    mesh = cpt.mesh_vertical_cylinder(length=2.0 * draft, radius=radius, center=center,
                                      resolution=(6, 24, 12)).immersed_part()
    return rigid_body(mesh, name=name, rotation_center=(xy[0], xy[1], -1.0),
                      center_of_mass=(xy[0], xy[1], -1.0))


# --------------------------------------------------------------------------------------------
# Dirty data (tests/data/dirty/): real solver output with irregular frequencies, gap
# resonances, negative damping, symmetry noise, a coarse grid with a gap
# --------------------------------------------------------------------------------------------

# Vertical circular cylinder for the lid / no-lid pair.
IRR_R, IRR_T = 8.0, 5.0  # m, radius and draft
IRR_RES = (6, 40, 5)  # panels along the bottom radius, around, along the immersed side
IRR_OMEGAS = np.round(np.arange(0.10, 2.70 + 1e-9, 0.02), 10)  # 131 frequencies
# Two-body WEC: a ring float around a spar with a heave plate (RM3-like, coarse mesh).
WEC_N = 32  # wedges around the axis
WEC_OMEGAS = np.round(np.arange(0.04, 2.0, 0.016), 10)  # 123 frequencies, no omega = 0 / inf
# Axisymmetric float on an ordinary (non-symmetric) mesh, lid from generate_lid.
AXI_R, AXI_T = 3.0, 2.5
AXI_OMEGAS = np.round(np.arange(0.10, 3.00 + 1e-9, 0.05), 10)  # 59 frequencies
# Demo hull on a coarse grid with a gap between 0.5 and 1.2 rad/s.
GAP_OMEGAS = np.round(np.concatenate([np.arange(0.1, 0.5 + 1e-9, 0.1),
                                      np.arange(1.2, 2.5 + 1e-9, 0.15)]), 10)


def axisymmetric_mesh(profile, n, name):
    """RotationSymmetricMesh (n wedges about z) of the meridian polyline `profile`.

    profile = [((r, z), n_panels_to_next_point), ..., ((r, z), 0)]; the wedge is one panel wide
    (angle 2 pi / n). Traverse the profile so that the outside of the body is on the right
    (e.g. top to bottom on the outer wall) for outward normals; lids are reoriented by Capytaine.
    """
    pts = [np.asarray(profile[0][0], dtype=float)]
    for ((a, k), (b, _)) in zip(profile[:-1], profile[1:]):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        pts.extend(a + (b - a) * t for t in np.linspace(0.0, 1.0, k + 1)[1:])
    p = np.array(pts)
    th = 2.0 * np.pi / n
    v0 = np.column_stack([p[:, 0], np.zeros(len(p)), p[:, 1]])
    v1 = np.column_stack([p[:, 0] * np.cos(th), p[:, 0] * np.sin(th), p[:, 1]])
    m = len(p)
    faces = np.array([(i, i + 1, m + i + 1, m + i) for i in range(m - 1)])
    wedge = cpt.Mesh(vertices=np.concatenate([v0, v1]), faces=faces, name=f"wedge_of_{name}")
    return cpt.RotationSymmetricMesh(wedge, n=n, name=name)


def symmetric_rigid_body(mesh, lid_mesh, *, name, rotation_center, center_of_mass):
    volume = cpt.FloatingBody(mesh=mesh.merged()).volume
    return cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh,
                            dofs=cpt.rigid_body_dofs(rotation_center=rotation_center),
                            center_of_mass=center_of_mass, mass=RHO * volume, name=name)


def cylinder_irregular_frequencies(radius, draft, omega_max):
    """Irregular frequencies of a truncated vertical cylinder without lid: eigenfrequencies of
    the interior Dirichlet problem, omega^2 = g k coth(k T), k = j_mn / R (J_m(j_mn) = 0).
    Only m = 0 (heave) and m = 1 (surge, sway, roll, pitch) are excited by rigid-body motions."""
    from scipy.special import jn_zeros
    out = []
    for m in (0, 1):
        for n_, j in enumerate(jn_zeros(m, 4), start=1):
            k = j / radius
            w = np.sqrt(G * k / np.tanh(k * draft))
            if w <= omega_max:
                out.append((m, n_, float(w)))
    return sorted(out, key=lambda x: x[2])


def diag_table(ds, label):
    """Per-diagonal summary: A range, B range, where B peaks, A(inf) if present."""
    omega, _ = omega_axis(ds)
    fin = np.isfinite(omega) & (omega > 0)
    for d in [str(x) for x in ds["radiating_dof"].values]:
        a = coupling(ds, "added_mass", d, d)
        b = coupling(ds, "radiation_damping", d, d)
        ainf = f" A(inf) {a[~np.isfinite(omega)][0]: .4e}" if (~np.isfinite(omega)).any() else ""
        print(f"[{label}] {d:>14}: A {a[fin].min(): .4e}..{a[fin].max(): .4e}{ainf}; B "
              f"{b[fin].min(): .4e}..{b[fin].max(): .4e}, B peak at omega = "
              f"{omega[fin][np.argmax(b[fin])]:.3f}")


def negative_damping_bands(ds, label):
    """Contiguous runs of negative diagonal damping: omega range, samples, min vs max B."""
    omega, _ = omega_axis(ds)
    fin = np.isfinite(omega) & (omega > 0)
    w = omega[fin]
    found = False
    for d in [str(x) for x in ds["radiating_dof"].values]:
        b = coupling(ds, "radiation_damping", d, d)[fin]
        scale = np.abs(b).max()
        if scale == 0.0 or b.min() >= -1e-9 * scale:
            continue
        neg = b < -1e-9 * scale
        edges = np.flatnonzero(np.diff(np.concatenate([[0], neg.astype(int), [0]])))
        for s, e in zip(edges[::2], edges[1::2]):
            found = True
            print(f"[{label}] B {d} < 0 at omega {w[s]:.3f}..{w[e - 1]:.3f} ({e - s} samples), "
                  f"min {b[s:e].min():.3e} = {b[s:e].min() / b.max():.3g} x max B {b.max():.3e}")
    if not found:
        print(f"[{label}] no negative diagonal damping")


def zero_couplings(ds, label, rel=1e-6):
    """Classify the couplings i-k by max over omega of |A_ik| and |B_ik| relative to
    sqrt(D_i D_k), D_i = max(max |X_ii|, 1e-6 x largest diagonal) (the floor keeps couplings of a
    noise diagonal such as yaw from looking large next to it): zero below `rel`."""
    omega, dim = omega_axis(ds)
    fin = np.isfinite(omega)
    dofs = [str(x) for x in ds["radiating_dof"].values]
    rels = []
    for var in ("added_mass", "radiation_damping"):
        x = np.abs(np.asarray(ds[var].transpose(dim, "influenced_dof", "radiating_dof").values)[fin])
        mx = x.max(axis=0)
        d = np.maximum(np.diag(mx), 1e-6 * np.diag(mx).max())
        rels.append(mx / np.sqrt(np.outer(d, d)))
    r = np.maximum(*rels)
    zero = [(dofs[i], dofs[k]) for i in range(len(dofs)) for k in range(len(dofs)) if r[i, k] < rel]
    zero_diag = [dofs[i] for i in range(len(dofs)) if r[i, i] < rel]
    print(f"[{label}] {len(zero)} of {len(dofs) ** 2} couplings numerically zero (< {rel:g}); "
          f"zero diagonals: {zero_diag}")
    nz = sorted(((r[i, k], dofs[i], dofs[k]) for i in range(len(dofs)) for k in range(len(dofs))
                 if i != k and r[i, k] >= rel), reverse=True)
    print(f"[{label}] nonzero off-diagonal couplings (relative size): "
          + ", ".join(f"{a}-{b} {v:.2g}" for v, a, b in nz))
    return zero


def irregular_report(ds_nolid, ds_lid, bands, label, half_width=0.1, tol=0.05):
    """Nolid vs lid, per diagonal, in windows of +-half_width around the theoretical irregular
    frequencies: samples deviating by more than tol (relative to the lid value), largest ratio."""
    omega, _ = omega_axis(ds_lid)
    fin = np.isfinite(omega) & (omega > 0)
    w = omega[fin]
    for m, n_, wmn in bands:
        win = np.abs(w - wmn) <= half_width
        print(f"[{label}] irregular frequency (m={m}, n={n_}) theory {wmn:.3f} rad/s; window "
              f"{w[win].min():.2f}..{w[win].max():.2f}")
        for d in DOF_NAMES[:5]:
            for var, sym in (("radiation_damping", "B"), ("added_mass", "A")):
                x0 = coupling(ds_nolid, var, d, d)[fin][win]
                x1 = coupling(ds_lid, var, d, d)[fin][win]
                scale = np.abs(coupling(ds_lid, var, d, d)[fin]).max()
                dev = np.abs(x0 - x1)
                bad = (dev > tol * np.abs(x1)) & (dev > 1e-3 * scale)
                if not bad.any():
                    continue
                j = np.argmax(dev)
                print(f"[{label}]   {sym}{d[:2]}: {bad.sum()} samples off by > {tol:.0%} "
                      f"({w[win][bad].min():.2f}..{w[win][bad].max():.2f}); worst at "
                      f"{w[win][j]:.2f}: nolid {x0[j]:.4e} vs lid {x1[j]:.4e} "
                      f"(ratio {x0[j] / x1[j]:.3g}, |diff| {dev[j] / scale:.3g} x max|lid|)")
    # Outside all windows
    outside = np.ones_like(w, dtype=bool)
    for _, _, wmn in bands:
        outside &= np.abs(w - wmn) > half_width
    for d in DOF_NAMES[:5]:
        for var, sym in (("radiation_damping", "B"), ("added_mass", "A")):
            x0 = coupling(ds_nolid, var, d, d)[fin][outside]
            x1 = coupling(ds_lid, var, d, d)[fin][outside]
            scale = np.abs(coupling(ds_lid, var, d, d)[fin]).max()
            print(f"[{label}]   outside the windows {sym}{d[:2]}: max |nolid - lid| = "
                  f"{np.abs(x0 - x1).max() / scale:.3g} x max|lid|")


def two_body_wec() -> cpt.Multibody:
    """The two-body device of `two_body_wec.nc` (see `make_dirty`)."""
    n = WEC_N
    float_hull = axisymmetric_mesh([((10.0, 0.0), 2), ((10.0, -2.0), 5), ((5.0, -2.0), 2),
                                    ((5.0, 0.0), 0)], n, "float")
    float_lid = axisymmetric_mesh([((10.0, 0.0), 5), ((5.0, 0.0), 0)], n, "float_lid")
    spar_hull = axisymmetric_mesh([((3.0, 0.0), 4), ((3.0, -4.0), 6), ((3.0, -29.0), 4),
                                   ((12.0, -29.0), 1), ((12.0, -30.0), 5), ((0.0, -30.0), 0)],
                                  n, "spar")
    spar_lid = axisymmetric_mesh([((3.0, 0.0), 3), ((0.0, 0.0), 0)], n, "spar_lid")
    wec = cpt.Multibody([
        symmetric_rigid_body(float_hull, float_lid, name="float",
                             rotation_center=(0.0, 0.0, -1.0), center_of_mass=(0.0, 0.0, -1.0)),
        symmetric_rigid_body(spar_hull, spar_lid, name="spar",
                             rotation_center=(0.0, 0.0, -20.0), center_of_mass=(0.0, 0.0, -20.0)),
    ], name="two_body_wec")
    for m in (float_hull, spar_hull):
        print(f"[two_body_wec] {m.name}: {m.nb_faces} panels, max radius "
              f"{m.merged().faces_radiuses.max():.3f} m")
    return wec


def make_dirty(plot_dir: Path | None) -> None:
    DIRTY_DIR.mkdir(parents=True, exist_ok=True)
    timings = {}

    # 1. Vertical cylinder R = 8 m, T = 5 m without and with lid: irregular frequencies.
    t0 = time.perf_counter()
    hull = cpt.mesh_vertical_cylinder(length=2.0 * IRR_T, radius=IRR_R, center=(0.0, 0.0, 0.0),
                                      resolution=(IRR_RES[0], IRR_RES[1], 2 * IRR_RES[2]),
                                      axial_symmetry=True, name="cylinder").immersed_part()
    # Capytaine's generate_lid() works on the wedge of a RotationSymmetricMesh and finds no
    # closed waterline there; the lid is the equivalent axisymmetric disk at z = 0.
    lid = cpt.mesh_disk(radius=IRR_R, center=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0),
                        resolution=(IRR_RES[0], IRR_RES[1]), axial_symmetry=True,
                        name="cylinder_lid")
    coords = {"omega": np.concatenate([IRR_OMEGAS, [np.inf]]), "water_depth": [np.inf],
              "rho": [RHO], "g": [G]}
    cyl = {}
    for with_lid in (False, True):
        body = symmetric_rigid_body(hull, lid if with_lid else None, name="cylinder",
                                    rotation_center=(0.0, 0.0, 0.0),
                                    center_of_mass=(0.0, 0.0, -2.0))
        tag = "lid_cylinder" if with_lid else "nolid_cylinder"
        print(f"[{tag}] max panel radius {hull.merged().faces_radiuses.max():.3f} m; Capytaine's "
              f"first irregular frequency estimate {body.first_irregular_frequency_estimate(g=G):.3f}"
              " rad/s")
        cyl[with_lid] = solve(body, coords, tag)
        write_netcdf(cyl[with_lid], DIRTY_DIR / f"{tag}.nc", "nc3")
    bands = cylinder_irregular_frequencies(IRR_R, IRR_T, IRR_OMEGAS.max())
    irregular_report(cyl[False], cyl[True], bands, "nolid_cylinder")
    negative_damping_bands(cyl[False], "nolid_cylinder")
    negative_damping_bands(cyl[True], "lid_cylinder")
    for with_lid, tag in ((False, "nolid_cylinder"), (True, "lid_cylinder")):
        diag_table(cyl[with_lid], tag)
    timings["cylinders"] = time.perf_counter() - t0

    # 2. Two-body WEC: ring float (outer R 10 m, inner R 5 m, draft 2 m) around a spar
    #    (column R 3 m down to z = -29 m, heave plate R 12 m, z = -29..-30 m), coaxial,
    #    2 m annular gap of open free surface between them; lids on both bodies.
    t0 = time.perf_counter()
    wec = two_body_wec()
    ds_wec = solve(wec, {"omega": WEC_OMEGAS, "water_depth": [np.inf], "rho": [RHO], "g": [G]},
                   "two_body_wec")
    write_netcdf(ds_wec, DIRTY_DIR / "two_body_wec.nc", "nc3")
    diag_table(ds_wec, "two_body_wec")
    negative_damping_bands(ds_wec, "two_body_wec")
    zero_couplings(ds_wec, "two_body_wec")
    timings["two_body_wec"] = time.perf_counter() - t0

    # 3. Axisymmetric float on an ordinary mesh (as most users mesh it): R = 3 m, T = 2.5 m,
    #    lid from generate_lid; yaw and the symmetry-forbidden couplings are solver noise.
    t0 = time.perf_counter()
    float_mesh = cpt.mesh_vertical_cylinder(length=2.0 * AXI_T, radius=AXI_R,
                                            center=(0.0, 0.0, 0.0),
                                            resolution=(5, 32, 8)).immersed_part()
    axi = rigid_body(float_mesh, name="float", rotation_center=(0.0, 0.0, 0.0),
                     center_of_mass=(0.0, 0.0, -0.5))
    print(f"[axisymmetric_float] max panel radius {float_mesh.faces_radiuses.max():.3f} m")
    ds_axi = solve(axi, {"omega": np.concatenate([AXI_OMEGAS, [np.inf]]),
                         "water_depth": [np.inf], "rho": [RHO], "g": [G]}, "axisymmetric_float")
    write_netcdf(ds_axi, DIRTY_DIR / "axisymmetric_float.nc", "nc3")
    diag_table(ds_axi, "axisymmetric_float")
    zero_couplings(ds_axi, "axisymmetric_float")
    omega, _ = omega_axis(ds_axi)
    physical = {("Surge", "Surge"), ("Sway", "Sway"), ("Heave", "Heave"), ("Roll", "Roll"),
                ("Pitch", "Pitch"), ("Surge", "Pitch"), ("Pitch", "Surge"), ("Sway", "Roll"),
                ("Roll", "Sway")}
    for var, sym in (("added_mass", "A"), ("radiation_damping", "B")):
        ref = np.abs(coupling(ds_axi, var, "Surge", "Surge")).max()
        noise = max((np.abs(coupling(ds_axi, var, i, k)).max(), i, k)
                    for i in DOF_NAMES for k in DOF_NAMES if (i, k) not in physical)
        yaw = np.abs(coupling(ds_axi, var, "Yaw", "Yaw")).max()
        print(f"[axisymmetric_float] max |{sym}66| = {yaw:.3e}; max |{sym}11| = {ref:.4e}; largest "
              f"symmetry-forbidden |{sym}| = {noise[0]:.3e} ({noise[1]}-{noise[2]})")
        for i, k in (("Heave", "Sway"), ("Heave", "Roll"), ("Surge", "Heave"), ("Surge", "Sway")):
            x = np.abs(coupling(ds_axi, var, i, k)).max()
            dii = np.abs(coupling(ds_axi, var, i, i)).max()
            dkk = np.abs(coupling(ds_axi, var, k, k)).max()
            print(f"[axisymmetric_float]   max |{sym} {i}-{k}| = {x:.3e} = {x / np.sqrt(dii * dkk):.2g}"
                  f" x sqrt(max|{sym}ii| max|{sym}kk|)")
    timings["axisymmetric_float"] = time.perf_counter() - t0

    # 4. The demo hull and mesh (2508 panels) on a coarse grid with a gap 0.5 -> 1.2 rad/s.
    t0 = time.perf_counter()
    ds_gap = solve(demo_body(), {"omega": np.concatenate([GAP_OMEGAS, [np.inf]]),
                                 "water_depth": [np.inf], "rho": [RHO], "g": [G]}, "coarse_gap")
    check_physical(ds_gap, "coarse_gap")
    write_netcdf(ds_gap, DIRTY_DIR / "coarse_gap.nc", "nc3")
    omega, _ = omega_axis(ds_gap)
    fin = np.isfinite(omega)
    steps = np.diff(omega[fin])
    print(f"[coarse_gap] omega = {omega.tolist()}; median step {np.median(steps):.3f}, largest "
          f"gap {steps.max():.3f} = {steps.max() / np.median(steps):.2f} x median")
    diag_table(ds_gap, "coarse_gap")
    demo_nc = DEMO_DIR / "demo.nc"
    if demo_nc.exists():
        demo = xr.open_dataset(demo_nc)
        dom = np.asarray(demo["omega"].values, dtype=float)
        dfin = np.isfinite(dom) & (dom > 0)
        for d in DOF_NAMES:
            b = coupling(demo, "radiation_damping", d, d)[dfin]
            bg = coupling(ds_gap, "radiation_damping", d, d)[fin]
            print(f"[coarse_gap] B{d[:2]}: demo.nc peak {b.max():.4e} at omega = "
                  f"{dom[dfin][np.argmax(b)]:.2f}; coarse_gap largest sample {bg.max():.4e} at "
                  f"{omega[fin][np.argmax(bg)]:.2f} ({bg.max() / b.max():.3f} x the peak)")
        diffs = []
        for w in omega:
            j = np.flatnonzero(dom == w)
            if len(j):
                for var in ("added_mass", "radiation_damping"):
                    a = np.asarray(demo[var].isel(omega=j[0]).values)
                    b = np.asarray(ds_gap[var].sel(omega=w).values)
                    diffs.append(np.abs(a - b).max() / max(np.abs(a).max(), 1e-300))
        print(f"[coarse_gap] {len(diffs) // 2} frequencies shared with demo.nc: max |coarse_gap - "
              f"demo| / max|demo| = {max(diffs):.3g}")
        demo.close()
    timings["coarse_gap"] = time.perf_counter() - t0

    print("[dirty] timings: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()))
    if plot_dir is not None:
        plot_couplings(cyl[False], plot_dir / "nolid_cylinder.png", "nolid_cylinder",
                       pairs=[("Heave", "Heave"), ("Pitch", "Pitch"), ("Surge", "Surge")])
        plot_couplings(cyl[True], plot_dir / "lid_cylinder.png", "lid_cylinder",
                       pairs=[("Heave", "Heave"), ("Pitch", "Pitch"), ("Surge", "Surge")])
        plot_couplings(ds_wec, plot_dir / "two_body_wec.png", "two_body_wec",
                       pairs=[("float__Heave", "float__Heave"), ("float__Surge", "float__Surge"),
                              ("spar__Pitch", "spar__Pitch"), ("float__Heave", "spar__Heave")])
        plot_couplings(ds_gap, plot_dir / "coarse_gap.png", "coarse_gap",
                       pairs=[("Heave", "Heave"), ("Pitch", "Pitch"), ("Sway", "Sway")])


# --------------------------------------------------------------------------------------------
# Checks and summaries
# --------------------------------------------------------------------------------------------

def make_speed(out_dir: Path) -> None:
    """The two-body device of `two_body_wec.nc` at 260 frequencies over its band (0.04..1.992
    rad/s), radiation only: the 12-DOF, 260-frequency file of fdi's speed target (issue 12).
    Not committed (616 kB); written to `out_dir`."""
    t0 = time.perf_counter()
    omegas = np.linspace(WEC_OMEGAS[0], WEC_OMEGAS[-1], 260)
    ds = solve(two_body_wec(), {"omega": omegas, "water_depth": [np.inf], "rho": [RHO], "g": [G]},
               "two_body_wec_260")
    out_dir.mkdir(parents=True, exist_ok=True)
    write_netcdf(ds, out_dir / "two_body_wec_260.nc", "nc3")
    print(f"[two_body_wec_260] {len(omegas)} frequencies {omegas[0]:.3f}..{omegas[-1]:.3f} rad/s, "
          f"{time.perf_counter() - t0:.1f} s")


def omega_axis(ds):
    """The omega values along the main frequency dimension, and that dimension's name."""
    for dim in ("omega", "period", "freq", "wavenumber", "wavelength"):
        if dim in ds.dims:
            return np.asarray(ds["omega"].values, dtype=float), dim
    raise ValueError("no frequency dimension")


def coupling(ds, var, i, k):
    """Coupling i-k of `var`: i = force (influenced) DOF, k = motion (radiating) DOF."""
    return np.asarray(ds[var].sel(influenced_dof=i, radiating_dof=k).values, dtype=float)


def check_physical(ds, label):
    """Fail loudly if the radiation data look unphysical."""
    omega, dim = omega_axis(ds)
    order = np.argsort(omega)
    omega = omega[order]
    finite = np.isfinite(omega) & (omega > 0)
    dofs = [str(d) for d in ds["radiating_dof"].values]
    problems = []
    for d in dofs:
        a = coupling(ds, "added_mass", d, d)[order]
        b = coupling(ds, "radiation_damping", d, d)[order]
        if np.any(~np.isfinite(a[np.isfinite(omega)])):
            problems.append(f"{d}: non-finite added mass")
        scale = np.abs(b[finite]).max()
        if scale > 0 and b[finite].min() < -1e-6 * scale:
            problems.append(f"{d}: negative damping {b[finite].min():.4g} (max {scale:.4g})")
        if omega[-1] == np.inf and b[-1] != 0.0:
            problems.append(f"{d}: B(inf) = {b[-1]} != 0")
    # Added mass and damping matrices symmetric (reciprocity) to solver accuracy.
    a_all = np.asarray(ds["added_mass"].transpose(dim, "influenced_dof", "radiating_dof").values)
    b_all = np.asarray(ds["radiation_damping"].transpose(dim, "influenced_dof", "radiating_dof").values)
    for name, m in (("A", a_all), ("B", b_all)):
        diag = np.abs(np.einsum("fii->fi", m)).max()
        asym = np.abs(m - np.swapaxes(m, 1, 2)).max()
        print(f"[{label}] {name}: max |X - X^T| = {asym:.3g} (max |diag| {diag:.3g})")
    if problems:
        raise RuntimeError(f"[{label}] unphysical data: " + "; ".join(problems))


def report_negative_damping(ds, label):
    omega, _ = omega_axis(ds)
    for d in [str(x) for x in ds["radiating_dof"].values]:
        b = coupling(ds, "radiation_damping", d, d)
        neg = omega[b < 0]
        if len(neg):
            print(f"[{label}] B {d}-{d} < 0 at omega = {np.round(neg, 3).tolist()}")


def print_demo_table(ds):
    omega, _ = omega_axis(ds)
    idx = {d: n + 1 for n, d in enumerate(DOF_NAMES)}
    print("[demo] omega (rad/s):", [float(w) for w in omega])
    print("[demo] coupling   A(0)          A(w_max)      A_inf         B min         B max"
          "         B(w_max)")
    for i, k in [("Heave", "Heave"), ("Heave", "Pitch"), ("Pitch", "Heave"), ("Pitch", "Pitch"),
                 ("Surge", "Surge"), ("Sway", "Sway"), ("Roll", "Roll"), ("Yaw", "Yaw"),
                 ("Sway", "Roll"), ("Sway", "Yaw"), ("Roll", "Yaw")]:
        a = coupling(ds, "added_mass", i, k)
        b = coupling(ds, "radiation_damping", i, k)
        fin = np.isfinite(omega) & (omega > 0)
        print(f"[demo] {idx[i]}-{idx[k]} {i[:2]}-{k[:2]} {a[0]: .6e} {a[fin][-1]: .6e} {a[-1]: .6e} "
              f"{b[fin].min(): .6e} {b[fin].max(): .6e} {b[fin][-1]: .6e}")


def plot_couplings(ds, path, label, pairs=(("Heave", "Heave"), ("Heave", "Pitch"),
                                           ("Pitch", "Heave"), ("Pitch", "Pitch"))):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    omega, _ = omega_axis(ds)
    fin = np.isfinite(omega) & (omega > 0)
    fig, axes = plt.subplots(2, len(pairs), figsize=(4 * len(pairs), 6))
    for col, (i, k) in enumerate(pairs):
        a = coupling(ds, "added_mass", i, k)
        b = coupling(ds, "radiation_damping", i, k)
        ax = axes[0, col]
        ax.plot(omega[fin], a[fin], ".-")
        if omega[-1] == np.inf:
            ax.axhline(a[-1], color="r", ls="--", label="A(inf)")
        if omega[0] == 0.0:
            ax.axhline(a[0], color="g", ls=":", label="A(0)")
        ax.set_title(f"{label} A {i}-{k}")
        if ax.get_legend_handles_labels()[0]:
            ax.legend()
        ax = axes[1, col]
        ax.plot(omega[fin], b[fin], ".-")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(f"{label} B {i}-{k}")
        ax.set_xlabel("omega [rad/s]")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    print(f"plotted {path}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=["demo", "fixtures", "dirty", "speed"],
                        help="generate only this part (speed: the 260-frequency two-body file, "
                             "only when asked for, to --out)")
    parser.add_argument("--out", type=Path, default=Path("speed-data"), metavar="DIR",
                        help="directory of the speed file (default speed-data)")
    parser.add_argument("--plot", type=Path, metavar="DIR",
                        help="also plot key couplings to PNG files in DIR (needs matplotlib)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    print(f"capytaine {cpt.__version__}, numpy {np.__version__}, xarray {xr.__version__}, "
          f"python {sys.version.split()[0]}")
    t0 = time.perf_counter()
    if args.only in (None, "demo"):
        make_demo(args.plot)
    if args.only in (None, "fixtures"):
        make_fixtures(args.plot)
    if args.only in (None, "dirty"):
        make_dirty(args.plot)
    if args.only == "speed":
        make_speed(args.out)
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
