"""The `bomb_nc4.nc` fixture of the fdi-io Capytaine reader tests: a NetCDF-4 declaring 1.5 M
frequencies x 6 x 6 of zlib-compressed zeros (one chunk of zeros written per radiation variable,
the other chunks unallocated at the fill value 0), 75 kB. Usage: make_bomb.py OUT.nc
"""
import sys
import numpy as np
import netCDF4

out = sys.argv[1]
n_f, n = 1_500_000, 6
with netCDF4.Dataset(out, "w", format="NETCDF4") as ds:
    ds.createDimension("omega", n_f)
    ds.createDimension("radiating_dof", n)
    ds.createDimension("influenced_dof", n)
    omega = ds.createVariable("omega", "f8", ("omega",), zlib=True, complevel=9, chunksizes=(100000,), fill_value=0.0)
    omega[:100000] = np.zeros(100000)
    for name in ["added_mass", "radiation_damping"]:
        v = ds.createVariable(name, "f8", ("omega", "radiating_dof", "influenced_dof"), zlib=True,
                              complevel=9, chunksizes=(100000, 6, 6), fill_value=0.0)
        v[:100000] = np.zeros((100000, 6, 6))
    for dim in ["radiating_dof", "influenced_dof"]:
        lab = ds.createVariable(dim, str, (dim,))
        for a, l in enumerate(["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]):
            lab[a] = l
    ds.createVariable("rho", "f8", ())[...] = 1025.0
    ds.createVariable("g", "f8", ())[...] = 9.81
