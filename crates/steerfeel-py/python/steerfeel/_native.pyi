"""Type stubs of steerfeel's native module (the Rust library, built by maturin). Import
``steerfeel``; see each object's docstring for the full documentation."""

import os
from typing import Any, Iterator, Literal, Mapping, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

from steerfeel._columns import Columns

__all__ = [
    "SteerfeelError",
    "SimulationError",
    "__version__",
    "Parameters",
    "Signal",
    "Simulator",
    "Design",
    "StudyResults",
    "schema",
    "simulate",
    "run_experiment",
    "feel",
    "match",
    "calibrate",
    "identify",
    "scaling_coefficient",
    "scaling_coefficients",
    "scaling_predict",
    "factors",
    "_restore_design",
    "_restore_results",
    "_restore_signal",
    "_restore_simulator",
    "RATIOS",
    "EQ_5_3",
    "SYSTEMS",
]

__version__: str
#: The nine HWA/EPS ratios of Eq. 5.3, in its order: J_em, J_wg, J_ww, J_sw, k_ms, k_tb, c_em, c_ms, c_sw.
RATIOS: list[str]
#: The arguments of Eq. 5.3 as study factors: the nine ratios and T_max.
EQ_5_3: list[str]
#: The systems: "eps", "hwa", "rwa".
SYSTEMS: list[str]

_FloatArray: TypeAlias = npt.NDArray[np.float64]
_ArrayLike: TypeAlias = npt.ArrayLike
_PathLike: TypeAlias = Union[str, "os.PathLike[str]"]
_ParamsLike: TypeAlias = Union["Parameters", _PathLike, None]
_System: TypeAlias = Literal["eps", "hwa", "rwa"]
_SolverName: TypeAlias = Literal["rk4", "dopri5", "rodas4"]
#: A port's input: None (zero), a Signal, a number (constant), or a (t, value) table of shape (n, 2).
_InputLike: TypeAlias = Union["Signal", float, _ArrayLike, None]

class SteerfeelError(ValueError):
    """Bad input: an unknown system, path or port, a value outside its domain, an ill-formed
    table or array, a step backwards in time."""

class SimulationError(RuntimeError):
    """A run that failed on valid input: divergence, no time constant, a search that did not settle."""

@final
class Parameters:
    """A parameter set: the embedded default (``Parameters()``) or a TOML file (``Parameters(path)``);
    values by dotted path, validated; eps keys inherited by hwa/rwa unless overridden. A mapping
    of its dotted keys: ``keys()``, ``values()``, ``items()``, ``iter``, ``len``, ``in``,
    ``dict(p)``, ``p[key]`` (``KeyError`` naming an unknown key and the closest known one) and
    ``p[key] = value`` (the checked ``set``)."""

    def __new__(cls, path: Optional[_PathLike] = None) -> Parameters: ...
    @staticmethod
    def embedded() -> Parameters: ...
    @staticmethod
    def from_file(path: _PathLike) -> Parameters: ...
    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> Parameters: ...
    @staticmethod
    def paths() -> list[str]: ...
    @staticmethod
    def spec(path: str) -> dict[str, Any]:
        """``{"path", "unit", "symbol", "meaning", "expected", "default"}`` of one key."""
    def get(self, path: str) -> float: ...
    def set(self, path: str, value: float) -> None: ...
    def __getitem__(self, path: str, /) -> float:
        """The value at ``path``; ``KeyError`` for an unknown path."""
    def __setitem__(self, path: str, value: float, /) -> None:
        """``set(path, value)``; ``KeyError`` for an unknown path, ``SteerfeelError`` for a rejected value."""
    def __contains__(self, key: object, /) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    def keys(self) -> list[str]:
        """The dotted paths (the TOML file's keys), in file order."""
    def values(self) -> list[float]: ...
    def items(self) -> list[tuple[str, float]]: ...
    def is_overridden(self, path: str) -> bool: ...
    def to_dict(self) -> dict[str, float]: ...
    def to_toml(self) -> str: ...
    def copy(self) -> Parameters: ...
    def __copy__(self) -> Parameters: ...
    def __deepcopy__(self, memo: Any) -> Parameters: ...
    def __eq__(self, other: object, /) -> bool: ...

def schema() -> dict[str, dict[str, Any]]:
    """Every key: ``{path: {"path", "unit", "symbol", "meaning", "expected", "default"}}``."""

@final
class Signal:
    """An input signal of time for one port: the forms of ``steerfeel simulate``."""

    @staticmethod
    def zero() -> Signal: ...
    @staticmethod
    def pulse(amplitude: float, duration: Optional[float] = None, start: float = 0.0) -> Signal:
        """``A (1(t - start) - 1(t - start - duration))`` (Eq. 4.5); duration defaults to the
        parameter set's ``excitation.duration``."""
    @staticmethod
    def step(amplitude: float, start: float = 0.0) -> Signal: ...
    @staticmethod
    def ramp(rate: float, duration: Optional[float] = None, start: float = 0.0) -> Signal: ...
    @staticmethod
    def sine(amplitude: float, frequency: float, start: float = 0.0) -> Signal: ...
    @staticmethod
    def table(data: _ArrayLike, values: Optional[_ArrayLike] = None) -> Signal:
        """Piecewise linear: ``data`` of shape (n, 2) (t, value), or ``table(times, values)``."""
    @staticmethod
    def table_csv(path: _PathLike) -> Signal: ...
    def __call__(self, t: Union[float, _ArrayLike]) -> Union[float, _FloatArray]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        """Pickles as its form and numbers (``_restore_signal``)."""
    def __copy__(self) -> Signal: ...
    def __deepcopy__(self, memo: Any, /) -> Signal: ...

def simulate(
    system: _System,
    motor_torque: _InputLike = None,
    *,
    driver_torque: _InputLike = None,
    rack_force: _InputLike = None,
    params: _ParamsLike = None,
    t_end: Optional[float] = None,
    sample: Optional[float] = None,
    t_eval: Optional[_ArrayLike] = None,
    x0: Union[_ArrayLike, Mapping[str, float], None] = None,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
) -> Columns:
    """The trajectory from rest (or ``x0``), every ``sample`` s (1 ms) to ``t_end`` (5 s) or at
    the uniform grid ``t_eval``: ``{"t": ..., state name: column, ..., port: input, ...,
    "torsion_bar_torque", "motor_shaft_torque"}`` of 1-D float64 arrays, ``units`` giving each
    column's SI unit. ``dt`` (RK4) may not exceed the sampling interval. Ctrl-C raises
    ``KeyboardInterrupt`` and stops the run."""

def run_experiment(
    params: _ParamsLike = None,
    *,
    amplitudes: Optional[Sequence[float]] = None,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    sample: Optional[float] = None,
    tau_fraction: Optional[float] = None,
    refine_tol: Optional[float] = None,
    horizon: Optional[float] = None,
) -> dict[str, Any]:
    """The paper's experiment: the keys of ``steerfeel paper --json``, plus
    ``reference_trajectory`` and ``best_trajectory``."""

def feel(
    manoeuvre: Literal["weave", "transition", "parking", "release"] = "weave",
    *,
    strategy: Literal["predictor", "emulation", "scale", "rack-force"] = "predictor",
    latency: Union[float, Sequence[float], None] = None,
    params: _ParamsLike = None,
    car: Union[str, "os.PathLike[str]", None] = None,
    speed: Optional[float] = None,
    stability: bool = False,
    map: bool = False,
    map_latency: Optional[Sequence[float]] = None,
    map_loss: Optional[Sequence[float]] = None,
    map_speed: Optional[Sequence[float]] = None,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
) -> dict[str, Any]:
    """Steering feel, EPS against SBW: every key of ``steerfeel feel --json`` (``eps``, ``sbw``,
    ``difference_pct``, ``tracking``, ``stability``, ``latency_sweep`` when ``latency`` is a list
    [ms], ``field_units``, ``published``, ``parameter_file``, ``car_file``, ...), plus ``units``
    (each figure's SI unit) and ``eps_history`` and ``sbw_history`` (``Columns`` of NumPy arrays,
    SI units). ``speed`` [km/h] as ``--speed``; ``stability=True`` adds ``stability_analysis``
    (``--stability``); ``map=True`` adds ``stability_map`` over ``map_latency`` [ms] x
    ``map_loss`` x ``map_speed`` [km/h] (``--map``; the weave only, both). Ctrl-C raises
    ``KeyboardInterrupt`` and stops the sweep."""

def match(
    strategy: Literal["scale", "filter", "emulation", "tracking", "optimal"] = "tracking",
    *,
    params: _ParamsLike = None,
    model: _ParamsLike = None,
    reference: _InputLike = None,
    hold: Literal["first", "zero"] = "first",
    rate: float = 1000.0,
    sample: float = 1e-3,
    angle_resolution: Optional[float] = None,
    encoder_resolution: Optional[float] = None,
    torque_resolution: Optional[float] = None,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
) -> dict[str, Any]:
    """Every matching strategy of the transient phase on ``params`` with the ECU's models from
    ``model``: the keys of ``steerfeel match --json`` (``strategies``, ``targets``, ``failed``,
    ``scaling_coefficient``, ...), plus ``times``, ``eps_angle`` and per strategy ``torques``
    (``{"t", "T_em"}``, the torque's corners) and ``angles`` (NumPy arrays, SI units)."""

def scaling_coefficient(
    params: _ParamsLike = None,
    *,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    sample: Optional[float] = None,
    tau_fraction: Optional[float] = None,
    refine_tol: Optional[float] = None,
    horizon: Optional[float] = None,
) -> dict[str, Any]:
    """s* of one set: ``scaling_coefficient``, ``amplitude``, ``mean_relative_error_pct``,
    ``excitation_window_error_pct``, ``tau_hwa``, ``criterion_met``, ``hwa_runs``."""

def scaling_predict(
    params: _ParamsLike = None,
    *,
    verify: bool = False,
    solver: Optional[Literal["rk4", "dopri5", "rodas4", "auto"]] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
) -> dict[str, Any]:
    """The predicted s* (reduced models and the fitted correction), the keys of ``steerfeel
    scaling predict --json``: ``predicted``, ``predicted_amplitude``, ``uncorrected``,
    ``correction``, ``correction_version``, ``in_fit_range``, ``rigid_body``,
    ``settled_angle_ratio``, ``tau_hwa``, ``eps_damping``, ``hwa_damping``,
    ``hwa_torsion_frequency``, ``ratios``; with ``verify=True`` (``--verify``) also
    ``searched``, ``searched_amplitude``, ``searched_error_pct``, ``relative_difference``,
    ``solver_choice``, ``solver_switch``."""

def calibrate(
    spec: _PathLike,
    params: _ParamsLike = None,
    *,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
) -> dict[str, Any]:
    """The calibration spec's fit, the keys of ``steerfeel calibrate --spec SPEC --json``
    (``start_cost``, ``cost``, ``evaluations``, ``failed_evaluations``, ``targets``,
    ``parameters``), plus ``params``: the fitted set as a ``Parameters``."""

def identify(
    system: _System,
    data: Union[_PathLike, Sequence[_PathLike]],
    free: Union[str, Sequence[str]],
    *,
    params: _ParamsLike = None,
    noise: Optional[Mapping[str, float]] = None,
    scaling_samples: int = 200,
) -> dict[str, Any]:
    """Free parameters fitted to bench logs, the keys of ``steerfeel identify --json``
    (``parameters`` with ``estimate``, ``std``, ``ci95``; ``correlation``, ``residual_rms``,
    ``noise``, ``warnings``, ``iterations``, ``converged``, for an HWA
    ``scaling_coefficient``), plus ``params``: the fitted set as a ``Parameters``."""

def scaling_coefficients(
    ratios: _ArrayLike,
    factors: Optional[Sequence[str]] = None,
    params: _ParamsLike = None,
    *,
    threads: Optional[int] = None,
    solver: Optional[_SolverName] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    sample: Optional[float] = None,
    tau_fraction: Optional[float] = None,
    refine_tol: Optional[float] = None,
    horizon: Optional[float] = None,
) -> dict[str, Any]:
    """s* of each row of ``ratios`` (shape (n, len(factors)); default factors ``RATIOS``): a dict
    of 1-D arrays ``index``, ``block``, the factors, ``s``, ``s_predicted``, ``amplitude``,
    ``mean_relative_error_pct``, ``excitation_window_error_pct``, ``tau_hwa`` (NaN where a set
    failed), ``criterion_met``, ``hwa_runs``, ``ok``, and the list ``reason``."""

def factors() -> list[dict[str, Any]]:
    """Every study factor: ``{"symbol", "name", "label", "path", "is_ratio"}``."""

@final
class Design:
    """A scaling study's design: factors, ranges and points in order."""

    @staticmethod
    def sweep(
        factors: Optional[Sequence[str]] = None,
        range: tuple[float, float] = ...,  # (0.25, 4.0)
        points: int = 9,
        params: _ParamsLike = None,
    ) -> Design: ...
    @staticmethod
    def saltelli(
        factors: Optional[Sequence[str]] = None,
        range: tuple[float, float] = ...,  # (0.25, 4.0)
        samples: int = 64,
        seed: int = 0,
        params: _ParamsLike = None,
    ) -> Design: ...
    @staticmethod
    def given(values: _ArrayLike, factors: Optional[Sequence[str]] = None, params: _ParamsLike = None) -> Design: ...
    @property
    def kind(self) -> Literal["sweep", "design", "given"]: ...
    @property
    def factors(self) -> list[str]: ...
    @property
    def ranges(self) -> list[tuple[float, float]]: ...
    @property
    def base_values(self) -> list[float]: ...
    @property
    def params(self) -> Parameters: ...
    @property
    def values(self) -> _FloatArray: ...
    @property
    def blocks(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def run(
        self,
        shard: Optional[tuple[int, int]] = None,
        *,
        threads: Optional[int] = None,
        solver: Optional[_SolverName] = None,
        dt: Optional[float] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        sample: Optional[float] = None,
        tau_fraction: Optional[float] = None,
        refine_tol: Optional[float] = None,
        horizon: Optional[float] = None,
    ) -> StudyResults: ...
    def merge(self, parts: Sequence[StudyResults]) -> StudyResults: ...
    def indices(
        self,
        points: Union["StudyResults", _PathLike],
        *,
        resamples: Optional[int] = None,
        confidence: Optional[float] = None,
        bootstrap_seed: Optional[int] = None,
    ) -> dict[str, Any]:
        """The Sobol' indices of a Saltelli design's whole results (or its ``points.csv``) with
        their bootstrap intervals, the keys of ``steerfeel scaling indices DIR --json``."""

@final
class StudyResults:
    """A study's (or a shard's) results, held as its ``points.csv`` bytes."""

    @property
    def shard(self) -> tuple[int, int]: ...
    @property
    def factors(self) -> list[str]: ...
    @property
    def design_len(self) -> int: ...
    def __len__(self) -> int: ...
    def points_csv(self) -> bytes: ...
    def write_points(self, path: _PathLike) -> None: ...
    def to_dict(self) -> dict[str, Any]:
        """The columns of ``scaling_coefficients`` (``s_predicted`` included)."""

@final
class Simulator:
    """One model stepped from Python: inputs by port, ``advance(t)``, state by name, ``reset()``.
    ``copy.copy``, ``copy.deepcopy`` and ``pickle`` keep time, state, held inputs, parameters and
    solver (the copy continues bit for bit); a call while another thread's call on the same
    simulator runs raises ``RuntimeError``."""

    def __new__(
        cls,
        system: _System,
        params: _ParamsLike = None,
        *,
        solver: Optional[_SolverName] = None,
        dt: Optional[float] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
    ) -> Simulator: ...
    @property
    def system(self) -> _System: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def ports(self) -> list[str]: ...
    @property
    def time(self) -> float: ...
    @property
    def state(self) -> _FloatArray: ...
    @property
    def inputs(self) -> dict[str, float]: ...
    @property
    def stats(self) -> dict[str, int]: ...
    @property
    def params(self) -> Parameters: ...
    @property
    def solver(self) -> dict[str, Any]:
        """``{"solver", "dt", "rtol", "atol"}``."""
    def state_dict(self) -> dict[str, float]: ...
    def input(self, port: str) -> float: ...
    def set_input(self, port: str, value: float) -> None: ...
    def set_inputs(self, values: Union[Mapping[str, float], Sequence[float], _ArrayLike]) -> None: ...
    def advance(self, t: float) -> None: ...
    def step(self, dt: float) -> None: ...
    def advance_interpolated(self, t: float, end: _ArrayLike) -> None: ...
    def set_state(self, t: float, x: _ArrayLike) -> None: ...
    def reset(self) -> None: ...
    def copy(self) -> Simulator: ...
    def __copy__(self) -> Simulator: ...
    def __deepcopy__(self, memo: Any, /) -> Simulator: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

def _restore_design(
    kind: str,
    factors: list[str],
    ranges: list[tuple[float, float]],
    count: Optional[int],
    seed: Optional[int],
    values: Optional[list[list[float]]],
    params: Parameters,
) -> Design: ...
def _restore_results(factors: list[str], design_len: int, index: int, count: int, csv: bytes) -> StudyResults: ...
def _restore_signal(form: str, numbers: list[float], values: Optional[list[float]] = None) -> Signal: ...
def _restore_simulator(
    system: str,
    params_toml: str,
    solver: str,
    dt: Optional[float],
    rtol: Optional[float],
    atol: Optional[float],
    time: float,
    state: list[float],
    inputs: list[float],
) -> Simulator: ...
