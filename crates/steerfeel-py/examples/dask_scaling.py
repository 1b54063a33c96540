"""The scaling study of Eq. 5.3 on Dask: a Saltelli design of s* = T_em'Amp / T_max over the
HWA/EPS parameter ratios, split into shards of a thousand points or more, each shard one Dask
task, the results merged into the `points.csv` that `steerfeel scaling design` writes -- byte for
byte the same file as a single run of the same design.

Dask schedules: each task is `steerfeel.scaling.run_shard(design, K, N)`. The design travels to
the worker pickled (as its recipe: factors, ranges, samples, seed, base parameters), the worker
evaluates s* at the points i with i % N == K - 1 on its cores (steerfeel's rayon, the GIL
released), and sends back the shard's `points.csv` bytes; `Design.merge` checks every point
against the design and joins them. Any failure of a point is a row of the file, not a lost task.

Run it on a local cluster (one worker per core, one thread each):

    pip install "dask[distributed]" && maturin develop --release -m crates/steerfeel-py/Cargo.toml
    python crates/steerfeel-py/examples/dask_scaling.py --samples 256 --out design

or on an existing cluster: `--scheduler tcp://HOST:8786` (then every worker needs the steerfeel
wheel installed). `--samples 256` is the README's 3072-point design over the ten factors of
Eq. 5.3; `steerfeel scaling design --samples 256 --range 0.25,4 --out design-cli` writes the same
`points.csv`. Add `--check-with steerfeel` (the path of the command-line program) to run that
and compare the bytes.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

import steerfeel
from steerfeel.scaling import Design, run_sharded


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=256, help="Saltelli base samples N (N (k + 2) points)")
    ap.add_argument("--factors", default=",".join(steerfeel.EQ_5_3), help="factors, comma separated")
    ap.add_argument("--range", default="0.25,4", help="LOWER,UPPER of every factor")
    ap.add_argument("--seed", type=int, default=0, help="seed of the Sobol' sequence")
    ap.add_argument("--points-per-task", type=int, default=1000, help="at least this many points per task")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="workers of the LocalCluster")
    ap.add_argument("--out", type=Path, required=True, help="folder for points.csv")
    ap.add_argument("--check-with", type=Path, help="the steerfeel program: run the same design and compare")
    args = ap.parse_args()

    lower, upper = (float(x) for x in args.range.split(","))
    design = Design.saltelli(
        factors=args.factors.split(","), range=(lower, upper), samples=args.samples, seed=args.seed
    )
    shards = max(1, len(design) // args.points_per_task)
    print(f"{design!r}: {shards} tasks of about {len(design) // shards} points")

    if args.scheduler:
        client = Client(args.scheduler)
        threads = None  # each task takes every core of its worker
    else:
        # Processes, as on a real cluster: the design and the results cross a process boundary.
        # One thread per worker and per task, one worker per core: no oversubscription.
        cluster = LocalCluster(
            n_workers=args.workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        )
        client = Client(cluster)
        threads = 1
    start = time.perf_counter()
    with client:
        results = run_sharded(client, design, shards, threads=threads)
    seconds = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    results.write_points(args.out / "points.csv")
    table = results.to_dict()
    failed = int((~table["ok"]).sum())
    print(f"{len(design)} points in {seconds:.1f} s ({failed} failed): {args.out / 'points.csv'}")
    print(f"s* from {table['s'][table['ok']].min():.4f} to {table['s'][table['ok']].max():.4f}")

    if args.check_with:
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [str(args.check_with), "--quiet", "scaling", "design", "--factors", args.factors,
                   "--range", args.range, "--samples", str(args.samples), "--seed", str(args.seed), "--out", tmp]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            same = (Path(tmp) / "points.csv").read_bytes() == results.points_csv()
        print("the same bytes as `steerfeel scaling design`:", same)
        return 0 if same else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
