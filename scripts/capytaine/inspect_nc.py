#!/usr/bin/env python3
"""Print the raw structure of Capytaine NetCDF files (like `ncdump -h`, plus label values).

Usage: /work/venv/bin/python scripts/capytaine/inspect_nc.py FILE.nc [FILE.nc ...]

Uses the netCDF4 library directly (no xarray decoding), so what is printed is what a
low-level reader sees: file format and magic bytes, dimensions, each variable's raw dtype,
dimensions, shape and attributes, the decoded values of the label and frequency variables,
and the global attributes.
"""

import sys

import netCDF4
import numpy as np

LABEL_VARS = ("radiating_dof", "influenced_dof", "complex", "space_coordinate", "body")
FREQ_VARS = ("omega", "freq", "period", "wavenumber", "wavelength")
SCALAR_VARS = ("g", "rho", "water_depth", "forward_speed", "wave_direction")


def show(path):
    with open(path, "rb") as f:
        magic = f.read(4)
    ds = netCDF4.Dataset(path)
    ds.set_auto_mask(False)
    print(f"=== {path}")
    print(f"format {ds.data_model}, magic {magic!r}")
    print("dimensions:")
    for name, dim in ds.dimensions.items():
        print(f"    {name} = {len(dim)}")
    print("variables:")
    for name, var in ds.variables.items():
        attrs = {k: var.getncattr(k) for k in var.ncattrs()}
        print(f"    {var.dtype} {name}{var.dimensions} shape {var.shape} {attrs}")
    print("values:")
    for name in LABEL_VARS + FREQ_VARS + SCALAR_VARS:
        if name in ds.variables:
            var = ds.variables[name]
            var.set_auto_chartostring(False)
            raw = var[...]
            if var.dtype == str:  # NetCDF-4 variable-length strings (NC_STRING)
                kind = "NC_STRING"
                vals = np.asarray(raw).tolist()
            elif var.dtype.kind == "S":  # NetCDF-3 char arrays (NC_CHAR), last dim = length
                kind = "NC_CHAR"
                rows = [raw] if raw.ndim == 1 else list(raw)
                vals = [b"".join(r).decode("utf-8") for r in rows]
            else:
                kind = str(var.dtype)
                vals = np.asarray(raw).tolist()
            print(f"    {name} [{kind}] = {vals!r}")
    print("global attributes:")
    for k in ds.ncattrs():
        print(f"    {k} = {ds.getncattr(k)!r}")
    ds.close()


if __name__ == "__main__":
    for p in sys.argv[1:]:
        show(p)
