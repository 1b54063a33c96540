"""The scaling study of Eq. 5.3: s* = T_em'Amp / T_max over the HWA/EPS parameter ratios and the
EPS-side factors, as ``steerfeel scaling`` runs it.

* ``Design.sweep`` / ``Design.saltelli`` / ``Design.given`` -- the study's points.
* ``Design.run(shard=(K, N))`` -- s* at the points of one shard (or all), on every core; returns
  ``StudyResults``, whose ``points_csv()`` is the ``points.csv`` that ``steerfeel scaling`` writes.
* ``Design.merge(parts)`` -- the whole study from its shards, byte for byte the single run's file.
* ``run_shard(design, K, N)`` -- the same as ``design.run(shard=(K, N))`` as a plain function, the
  unit of work to hand to a distributed engine.
* ``run_sharded(executor, design, N)`` -- the N shards submitted to an executor (a Dask
  ``distributed.Client``, a ``concurrent.futures`` pool), gathered and merged: the engine
  schedules them (see ``examples/dask_scaling.py``).
* ``Design.indices(results)`` -- the Sobol' indices of a Saltelli design's results (or of its
  ``points.csv``) with their bootstrap intervals, as ``steerfeel scaling indices --json``.
* ``scaling_coefficient`` / ``scaling_coefficients`` -- s* of one set, of a batch of ratio sets;
  ``scaling_predict`` -- the predicted s* (no simulation), as ``steerfeel scaling predict``.
* ``factors()``, ``RATIOS``, ``EQ_5_3`` -- the factors' names.

Designs and results pickle (a design as its recipe, results as their bytes), so they travel to
and from worker processes.
"""

from typing import Any, Literal, Optional, Protocol

from steerfeel._native import (
    EQ_5_3,
    RATIOS,
    Design,
    StudyResults,
    factors,
    scaling_coefficient,
    scaling_coefficients,
    scaling_predict,
)

__all__ = [
    "EQ_5_3",
    "RATIOS",
    "Design",
    "StudyResults",
    "factors",
    "run_shard",
    "run_sharded",
    "scaling_coefficient",
    "scaling_coefficients",
    "scaling_predict",
]


def run_shard(
    design: Design,
    index: int,
    count: int,
    *,
    threads: Optional[int] = None,
    solver: Optional[Literal["rk4", "dopri5", "rodas4"]] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    sample: Optional[float] = None,
    tau_fraction: Optional[float] = None,
    refine_tol: Optional[float] = None,
    horizon: Optional[float] = None,
) -> StudyResults:
    """s* at the points of shard ``index`` of ``count`` of ``design`` (the points i with
    i % count == index - 1): ``design.run(shard=(index, count), ...)``. Keywords as
    ``Design.run``."""
    return design.run(
        shard=(index, count),
        threads=threads,
        solver=solver,
        dt=dt,
        rtol=rtol,
        atol=atol,
        sample=sample,
        tau_fraction=tau_fraction,
        refine_tol=refine_tol,
        horizon=horizon,
    )


class Executor(Protocol):
    """What ``run_sharded`` needs of an engine: ``submit(fn, *args, **kwargs)`` returning a
    future with ``result()`` -- a Dask ``distributed.Client`` or a ``concurrent.futures``
    executor."""

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Any: ...


def run_sharded(
    executor: Executor,
    design: Design,
    shards: int,
    *,
    threads: Optional[int] = None,
    solver: Optional[Literal["rk4", "dopri5", "rodas4"]] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    sample: Optional[float] = None,
    tau_fraction: Optional[float] = None,
    refine_tol: Optional[float] = None,
    horizon: Optional[float] = None,
) -> StudyResults:
    """The whole study of ``design`` run as ``shards`` tasks on ``executor``: one
    ``run_shard(design, K, shards)`` task per shard, submitted at once and scheduled by the
    engine (the design travels to the workers pickled, the results come back as their
    ``points.csv`` bytes), then merged (``Design.merge``): the same bytes as a single run of the
    design, and as ``steerfeel scaling`` writes. ``threads`` is each task's thread count (None:
    every core of its worker); the other keywords as ``Design.run``."""
    if shards < 1:
        raise ValueError(f"shards = {shards}: expected at least 1")
    settings = dict(
        threads=threads,
        solver=solver,
        dt=dt,
        rtol=rtol,
        atol=atol,
        sample=sample,
        tau_fraction=tau_fraction,
        refine_tol=refine_tol,
        horizon=horizon,
    )
    futures = [executor.submit(run_shard, design, k, shards, **settings) for k in range(1, shards + 1)]
    return design.merge([f.result() for f in futures])
