"""The scaling study of Eq. 5.3 on Dask (`dask.distributed`): a Saltelli design of 2004 points
split into 2 tasks of 1002 points, run on a LocalCluster of 2 worker processes, merged into the
`points.csv` that `steerfeel scaling design` writes for the same design in one process --
compared byte for byte.

Why processes (`processes=True`), not threads: a real cluster's workers are other processes or
machines, so the design must travel pickled and the results come back serialised; threads in
one process would share the design object and prove nothing about that. One thread per worker
and `threads=1` per task: two single-threaded workers fill the machine's two cores without
oversubscribing them.

The search runs with RK4 at 0.2 ms (on the command line `--dt 2e-4`), about a third cheaper than
the default Dopri5 on these sets and stable over [0.5, 2]: the test is about distribution and
merging, which must give the same bytes whatever the solver; `examples/dask_scaling.py` runs the
default settings on a larger design.
"""

import time

import pytest

distributed = pytest.importorskip("dask.distributed")

import steerfeel  # noqa: E402
from steerfeel.scaling import Design  # noqa: E402

SAMPLES = 167  # 167 x (10 + 2) = 2004 points
RANGE = (0.5, 2.0)
SHARDS = 2
SOLVER = dict(dt=2e-4)


def test_a_design_on_dask_merges_into_the_command_lines_points_csv(run_cli, tmp_path):
    design = Design.saltelli(range=RANGE, samples=SAMPLES, seed=0)
    assert len(design) == 2004 and design.factors == steerfeel.EQ_5_3
    start = time.perf_counter()
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        futures = [client.submit(steerfeel.scaling.run_shard, design, k, SHARDS, threads=1, **SOLVER) for k in (1, 2)]
        parts = client.gather(futures)
        # Where each result lives: the worker that computed it.
        where = {f.key: w for w, keys in client.has_what().items() for f in futures if f.key in keys}
    merged = design.merge(parts)
    dask_seconds = time.perf_counter() - start
    assert [len(p) for p in parts] == [1002, 1002]
    assert [p.shard for p in parts] == [(1, 2), (2, 2)]
    # Dask scheduled the two shards on the two worker processes.
    assert len(set(where.values())) == 2, f"both tasks on one worker: {where}"

    start = time.perf_counter()
    run_cli(
        "--quiet", "scaling", "design", "--samples", str(SAMPLES), "--range", f"{RANGE[0]},{RANGE[1]}",
        "--seed", "0", "--dt", "2e-4", "--out", str(tmp_path / "cli"),
    )
    cli_seconds = time.perf_counter() - start
    cli = (tmp_path / "cli" / "points.csv").read_bytes()
    assert merged.points_csv() == cli
    table = merged.to_dict()
    # A point whose search fails is a row with its reason, not a gap; over [0.5, 2] nearly all
    # converge (0.85 % failed over [0.25, 4] in the README's 3072-point design).
    failed = [(i, r) for i, (ok, r) in enumerate(zip(table["ok"], table["reason"])) if not ok]
    assert all(r for _, r in failed) and len(failed) <= len(design) // 100, failed
    print(f"dask: {dask_seconds:.1f} s, command line: {cli_seconds:.1f} s, {len(design)} points")
