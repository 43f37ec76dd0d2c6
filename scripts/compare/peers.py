#!/usr/bin/env python3
"""Side-by-side accuracy at the same order: fdi, the original MSS toolbox and scikit-rf.

Runs `fdi fit` on the WAMIT FPSO at fixed orders and compares, per coupling and order, the
smaller of R²_A and R²_B (on the same 58 frequencies) with the toolbox's order sweep and with
scikit-rf vector fitting (the best of its start variants), from the peers' results stored in
DATA/baseline. Prints a Markdown table and a summary. Exits 1 if any fdi fit is unstable, if
fewer than --at-least coupling-orders match or beat the toolbox, or, with --check, unless fdi
is at least as accurate as every stable toolbox fit at the same order (within --tolerance).

usage: peers.py FDI_BINARY DATA_DIR [--orders 2-8] [--at-least N] [--check] [--tolerance 1e-3]
"""
import argparse
import json
import subprocess
import sys


def fdi_fits(fdi, fpso, couplings, order):
    """fdi's model file for every coupling at one fixed order, on every sample as the peers
    (A∞ given, no cleaning, passivity checked). Exit code 3 (some verdict `fail`) is expected
    at low orders."""
    args = [fdi, "fit", fpso, "--json", "--no-clean", "--passivity", "check",
            "--couplings", ",".join(f"{i}-{k}" for i, k in couplings)]
    for i, k in couplings:
        args += ["--order", f"{i}-{k}={order}"]
    run = subprocess.run(args, capture_output=True, text=True)
    if run.returncode not in (0, 3):
        sys.exit(f"fdi fit failed ({run.returncode}): {run.stderr}")
    return {(c["i"], c["k"]): c for c in json.loads(run.stdout)["couplings"]}


def admissible(poles, omega):
    """fdi's pole admissibility rule (docs/trust.md), from the poles and the sample grid."""
    d = [b - a for a, b in zip(omega, omega[1:])]
    for re, im in poles:
        wn = (re * re + im * im) ** 0.5
        zeta = 1.0 if im == 0 else -re / wn
        if re >= 0:
            return False
        if wn < omega[0] or wn > omega[-1]:
            need = 0.3
        else:
            j = min(max(i for i, w in enumerate(omega) if w <= wn), len(d) - 1)
            need = min(d[j] / (2 * wn), 1.0)
        if zeta < need * (1 - 1e-6):
            return False
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fdi")
    ap.add_argument("data")
    ap.add_argument("--orders", default="2-8")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--at-least", type=int, default=0)
    ap.add_argument("--summary", action="store_true", help="print the summary only")
    ap.add_argument("--tolerance", type=float, default=1e-3)
    a = ap.parse_args()
    lo, hi = (int(x) for x in a.orders.split("-"))
    mss = json.load(open(f"{a.data}/baseline/mss-octave-fpso.json"))
    skrf = json.load(open(f"{a.data}/baseline/skrf-vf-fpso.json"))
    toolbox = {
        (c["i"], c["j"]): {s["order"]: s for s in c["sweep"]}
        for c in mss["couplings"]
        if c["method"] == "WA"
    }
    vf = {}
    for c in skrf["couplings"]:
        best = {}
        for f in c["fits"]:
            key = min(f["R2A"], f["R2B"])
            if f["order"] not in best or key > min(best[f["order"]]["R2A"], best[f["order"]]["R2B"]):
                best[f["order"]] = f
        vf[(c["i"], c["j"])] = best
    couplings = sorted(toolbox)
    demo = json.load(open(f"{a.data}/mss-fpso-demo/fpso.json"))
    omega = demo["freqs"][1:]  # the 58 frequencies every peer fitted (w = 0 dropped)
    rows, fails = [], []
    stats = {"fdi_admissible": 0, "vf_admissible": 0, "n": 0, "ge_toolbox": 0, "ge_skrf": 0, "n_skrf": 0, "fdi_stable": 0,
             "tb_stable": 0, "diag": 0, "fdi_passive": 0, "tb_passive": 0, "vf_passive": 0}
    for n in range(lo, hi + 1):
        fits = fdi_fits(a.fdi, f"{a.data}/wamit-fpso/fpso.1", couplings, n)
        for (i, k) in couplings:
            f = fits[(i, k)]
            t = toolbox[(i, k)].get(n)
            v = vf.get((i, k), {}).get(n)
            ours = min(f["r2_a"], f["r2_b"])
            theirs = min(t["R2A"], t["R2B"]) if t else None
            vfr = min(v["R2A"], v["R2B"]) if v else None
            stats["n"] += 1
            stats["fdi_stable"] += f["stable"]
            stats["fdi_admissible"] += admissible(f["poles"], omega)
            if t:
                stats["tb_stable"] += t["stable"]
                stats["ge_toolbox"] += ours >= theirs - 1e-4
                if t["stable"] and ours < theirs - a.tolerance:
                    fails.append(f"{i}-{k} order {n}: fdi {ours:.4f} < toolbox {theirs:.4f}")
            if v:
                stats["n_skrf"] += 1
                stats["ge_skrf"] += ours >= vfr - 1e-4
                stats["vf_admissible"] += admissible(list(zip(v["poles_re"], v["poles_im"])), omega)
            if i == k:
                stats["diag"] += 1
                stats["fdi_passive"] += f["passive"] is True
                stats["tb_passive"] += bool(t and t["passive"])
                stats["vf_passive"] += bool(v and v["passive"])
            fmt = lambda x: "-" if x is None else f"{x:.4f}"
            rows.append(f"| {i}-{k} | {n} | {ours:.4f}{'' if f['stable'] else ' (unstable)'} | "
                        f"{fmt(theirs)}{'' if not t or t['stable'] else ' (unstable)'} | {fmt(vfr)} |")
    if not a.summary:
        print("| coupling | order | fdi min R² | toolbox min R² | scikit-rf min R² |")
        print("|---|---|---|---|---|")
        print("\n".join(rows))
        print()
    s = stats
    print(f"{s['n']} coupling-orders: fdi >= toolbox in {s['ge_toolbox']}, "
          f">= scikit-rf in {s['ge_skrf']} of {s['n_skrf']} (within 1e-4); "
          f"stable: fdi {s['fdi_stable']}, toolbox {s['tb_stable']}; "
          f"diagonal fits passive: fdi {s['fdi_passive']}, toolbox {s['tb_passive']}, "
          f"scikit-rf {s['vf_passive']} of {s['diag']}; "
          f"admissible poles: fdi {s['fdi_admissible']} of {s['n']}, "
          f"scikit-rf {s['vf_admissible']} of {s['n_skrf']}")
    if fails:
        print("worse than a stable toolbox fit at the same order:\n  " + "\n  ".join(fails))
    bad = (a.check and fails) or s["fdi_stable"] < s["n"] or s["ge_toolbox"] < a.at_least
    if bad:
        print(f"FAILED: unstable fits or fewer than {a.at_least} matches of the toolbox")
        sys.exit(1)


if __name__ == "__main__":
    main()
