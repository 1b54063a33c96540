#!/usr/bin/env python3
"""Cross-check of `steerfeel scaling`'s Sobol' indices against SALib (not run in CI).

steerfeel's Saltelli design has SALib's row order (`SALib.sample.sobol.sample(...,
calc_second_order=False)`: for each base sample j the rows A_j, AB_j^(1) .. AB_j^(k), B_j), and
its estimators are SALib's (first order: Saltelli et al. 2010; total: Jansen; outputs centred on
their mean). So SALib's `sobol.analyze` on steerfeel's own outputs must give the same S1 and ST
to round-off; only the bootstrap confidence half-widths differ (another random resampling), and
should agree to within their own sampling noise (a few tens of percent at 100-1000 resamples).

Two checks, each on the same model outputs for both tools:

  ours   steerfeel samples the design (`steerfeel scaling design`), SALib analyses its points.csv
  salib  SALib samples (`sobol.sample`, scrambled, in log2 of each factor's range), steerfeel
         evaluates those points (`steerfeel scaling eval --points FILE`, which recognises
         Saltelli's layout and computes its indices), SALib analyses the same outputs

Base samples with a failed point (its `status` is `failed`) are left out of both analyses, as
steerfeel does. Prints a table per check: each factor's S1 and ST from steerfeel and SALib, their
difference, and both confidence half-widths; exits 1 if an index differs by more than --tol.

    pip install SALib
    cargo build --release
    python3 bench/salib_check.py                                  # both checks, N = 64, 10 factors
    python3 bench/salib_check.py --samples 128 --factors J_em,J_sw,c_em,k_tb --mode ours
    python3 bench/salib_check.py --dir /tmp/run                   # analyse an existing design folder
"""

import argparse
import csv
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
from SALib.analyze import sobol as sobol_analyze
from SALib.sample import sobol as sobol_sample

ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_BIN = ROOT / "target" / "release" / "steerfeel"


def run(cmd):
    print("$", " ".join(str(c) for c in cmd), file=sys.stderr)
    subprocess.run([str(c) for c in cmd], check=True, stdout=subprocess.DEVNULL)


def read_points(folder):
    """The factors (CSV symbols), rows and s* (None for a failed point) of a study folder."""
    study = json.loads((folder / "study.json").read_text())["study"]
    with open(folder / "points.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    s = [float(r["s"]) if r["status"] == "ok" else None for r in rows]
    return study, rows, s


def complete_groups(s, k):
    """Y of the base samples whose k + 2 outputs all succeeded, in SALib's layout."""
    groups = [s[i : i + k + 2] for i in range(0, len(s), k + 2)]
    kept = [g for g in groups if all(v is not None for v in g)]
    return np.array([v for g in kept for v in g], dtype=float), len(groups) - len(kept)


def read_indices(folder):
    with open(folder / "indices.csv", newline="") as f:
        return {r["factor"]: {k: float(v) for k, v in r.items() if k != "factor"} for r in csv.DictReader(f)}


def compare(title, factors, ours, salib, dropped, tol):
    print(f"\n{title} ({dropped} base samples left out for failed points)")
    print(f"{'factor':<7} {'S1 ours':>9} {'S1 SALib':>9} {'diff':>9} {'conf ours':>9} {'conf SALib':>10}"
          f"   {'ST ours':>9} {'ST SALib':>9} {'diff':>9} {'conf ours':>9} {'conf SALib':>10}")
    worst = 0.0
    for j, f in enumerate(factors):
        o = ours[f]
        d1 = o["S1"] - salib["S1"][j]
        dt = o["ST"] - salib["ST"][j]
        worst = max(worst, abs(d1), abs(dt))
        print(f"{f:<7} {o['S1']:9.5f} {salib['S1'][j]:9.5f} {d1:9.1e} {o['S1_conf']:9.5f} {salib['S1_conf'][j]:10.5f}"
              f"   {o['ST']:9.5f} {salib['ST'][j]:9.5f} {dt:9.1e} {o['ST_conf']:9.5f} {salib['ST_conf'][j]:10.5f}")
    ratio = [ours[f]["S1_conf"] / salib["S1_conf"][j] for j, f in enumerate(factors) if salib["S1_conf"][j] > 0]
    ratio += [ours[f]["ST_conf"] / salib["ST_conf"][j] for j, f in enumerate(factors) if salib["ST_conf"][j] > 0]
    print(f"largest index difference {worst:.2e} (tolerance {tol:g}); confidence half-width ratio ours/SALib: "
          f"median {np.median(ratio):.3f}, range {min(ratio):.3f} to {max(ratio):.3f}")
    return worst <= tol


def analyse(study, s, args):
    k = len(study["factors"])
    y, dropped = complete_groups(s, k)
    problem = {"num_vars": k, "names": study["factors"], "bounds": [[0.0, 1.0]] * k}
    si = sobol_analyze.analyze(problem, y, calc_second_order=False, num_resamples=args.resamples,
                               conf_level=args.confidence, seed=args.salib_seed)
    return si, dropped


def check_ours(args, work):
    folder = pathlib.Path(args.dir) if args.dir else work / "ours"
    if not args.dir:
        run([args.bin, "scaling", "design", "--samples", args.samples, "--seed", args.seed, "--factors",
             args.factors, "--range", args.range, "--resamples", args.resamples, "--confidence",
             args.confidence, "--out", folder, "-q", *args.solver])
    study, _, s = read_points(folder)
    si, dropped = analyse(study, s, args)
    return compare(f"steerfeel's design, N = {study['samples']}, {len(s)} points: steerfeel vs SALib analyze",
                   study["factors"], read_indices(folder), si, dropped, args.tol)


def check_salib(args, work):
    lo, hi = (float(x) for x in args.range.split(","))
    names = args.factors.split(",")
    k = len(names)
    problem = {"num_vars": k, "names": names, "bounds": [[math.log2(lo), math.log2(hi)]] * k}
    x = sobol_sample.sample(problem, args.samples, calc_second_order=False, scramble=True, seed=args.seed)
    points = work / "salib_points.csv"
    with open(points, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in x:
            w.writerow([repr(float(2.0 ** v)) for v in row])
    folder = work / "salib"
    run([args.bin, "scaling", "eval", "--points", points, "--resamples", args.resamples, "--confidence",
         args.confidence, "--out", folder, "-q", *args.solver])
    study, _, s = read_points(folder)
    si, dropped = analyse(study, s, args)
    return compare(f"SALib's sobol.sample, N = {args.samples}, {len(s)} points: steerfeel vs SALib analyze",
                   study["factors"], read_indices(folder), si, dropped, args.tol)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default=DEFAULT_BIN, help="the steerfeel binary (default: target/release/steerfeel)")
    p.add_argument("--mode", choices=["ours", "salib", "both"], default="both")
    p.add_argument("--factors", default="J_em,J_wg,J_ww,J_sw,k_ms,k_tb,c_em,c_ms,c_sw,T_max")
    p.add_argument("--range", default="0.25,4")
    p.add_argument("--samples", type=int, default=64, help="base samples N (a power of 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of the design (steerfeel's or SALib's)")
    p.add_argument("--resamples", type=int, default=1000, help="bootstrap resamples of both tools")
    p.add_argument("--confidence", type=float, default=0.95)
    p.add_argument("--salib-seed", type=int, default=1, help="seed of SALib's bootstrap")
    p.add_argument("--tol", type=float, default=1e-9, help="largest index difference accepted")
    p.add_argument("--dir", help="analyse this existing design folder instead of running one (mode ours)")
    p.add_argument("solver", nargs="*", help="solver options passed on after --, e.g. -- --solver rk4 --dt 1e-4")
    args = p.parse_args()
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        if args.mode in ("ours", "both"):
            ok &= check_ours(args, work)
        if args.mode in ("salib", "both"):
            ok &= check_salib(args, work)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
