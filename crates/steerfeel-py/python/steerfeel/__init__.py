"""steerfeel: column EPS and steer-by-wire (HWA, RWA) steering models, and the experiment of
"Driving torque for a steer-by-wire system hand wheel actuator based on the reference driving
torque from an electric power steering system".

The computation is steerfeel's Rust library (the native module ``steerfeel._native``); this
package re-exports it:

* ``Parameters`` -- a parameter set: the embedded default, a TOML file, get/set by dotted path,
  a mapping of its dotted keys (``dict(p)``); ``schema()`` -- every key's unit, symbol, meaning
  and default.
* ``simulate(system, motor_torque, ...)`` -- one system under open-loop inputs (``Signal``
  forms, numbers or NumPy tables) from rest or ``x0``, its trajectory, inputs and torques as
  ``Columns`` (a dict of NumPy columns with their ``units``).
* ``run_experiment(params)`` -- the paper's experiment, the figures of ``steerfeel paper --json``.
* ``feel(manoeuvre)`` -- steering feel, EPS against SBW: the weave (ISO 13674-1), transition or
  parking on both closed-loop cars, the keys of ``steerfeel feel --json`` plus both histories
  (``speed=``, ``stability=True``, ``map=True`` as ``--speed``, ``--stability``, ``--map``).
* ``match(strategy, params=, model=, reference=)`` -- the transient phase: every matching
  strategy judged against the EPS reference, the keys of ``steerfeel match --json`` plus each
  strategy's torque and angle as NumPy arrays.
* ``scaling_coefficient(params)`` / ``scaling_coefficients(ratios)`` -- s* of Eq. 5.1 for one set
  or a batch of Eq. 5.3 ratio sets; ``scaling_predict(params)`` -- the predicted s*, the keys of
  ``steerfeel scaling predict --json``; ``steerfeel.scaling`` has the study's designs, shards
  and Sobol' indices (``Design.indices``).
* ``calibrate(spec)`` / ``identify(system, data, free)`` -- parameters fitted to targets or to
  bench logs, the keys of ``steerfeel calibrate --json`` / ``steerfeel identify --json`` plus
  the fitted ``Parameters``.
* ``Simulator(system)`` -- one model stepped from Python (co-simulation, controllers); it
  copies and pickles with its state.
* ``SteerfeelError`` (a ``ValueError``: bad input) and ``SimulationError`` (a ``RuntimeError``:
  a run that failed, e.g. diverged). A missing file raises ``FileNotFoundError``; Ctrl-C raises
  ``KeyboardInterrupt`` within 50 ms of it in the long calls and stops their work.
"""

from steerfeel._native import (
    EQ_5_3,
    RATIOS,
    SYSTEMS,
    Parameters,
    Signal,
    SimulationError,
    Simulator,
    SteerfeelError,
    __version__,
    calibrate,
    feel,
    identify,
    match,
    run_experiment,
    scaling_coefficient,
    scaling_coefficients,
    scaling_predict,
    schema,
    simulate,
)
from steerfeel import scaling
from steerfeel._columns import Columns

__all__ = [
    "Columns",
    "EQ_5_3",
    "RATIOS",
    "SYSTEMS",
    "Parameters",
    "Signal",
    "SimulationError",
    "Simulator",
    "SteerfeelError",
    "__version__",
    "calibrate",
    "feel",
    "identify",
    "match",
    "run_experiment",
    "scaling",
    "scaling_coefficient",
    "scaling_coefficients",
    "scaling_predict",
    "schema",
    "simulate",
]
