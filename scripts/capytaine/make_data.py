#!/usr/bin/env python3
"""Generate fdi's demo dataset and Capytaine reader fixtures with the Capytaine BEM solver.

Usage (from the repository root or anywhere):

    /work/venv/bin/python scripts/capytaine/make_data.py [--only demo|fixtures] [--plot DIR]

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
    print(f"wrote {path.relative_to(REPO)} ({path.stat().st_size} bytes, {kind})")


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
# Checks and summaries
# --------------------------------------------------------------------------------------------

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
    parser.add_argument("--only", choices=["demo", "fixtures"], help="generate only this part")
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
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
