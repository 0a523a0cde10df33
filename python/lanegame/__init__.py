"""lanegame from Python: adaptive robust level-k game-theoretic lane changing in SUMO.

The package wraps the same library as the ``lanegame`` command line (a run from Python and
from the command line give the same record):

- :func:`run`, :func:`compare` and :func:`sweep` take the command line's options as keyword
  arguments (``set`` is a dict of scenario overrides, as ``--set FIELD=VALUE`` takes);
- :func:`load_records`, :func:`summary` and :func:`to_dataframe` read run records;
- :class:`Planner` is the decision of the co-simulation loop, for a user's own SUMO loop;
- :mod:`lanegame.gym` holds the Gymnasium environment ``lanegame/LaneChange-v0``.

Bad input raises ``ValueError`` with the command line's one-line message; a file that cannot
be read or written raises ``OSError`` (``FileNotFoundError`` when missing), a SUMO failure ``RuntimeError``. SUMO (``libsumo``) is
imported from the Python the package is loaded into.
"""

from __future__ import annotations

import io
import json
import math
import os
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _lanegame

__all__ = [
    "Planner",
    "bundled_scenario",
    "compare",
    "load_records",
    "run",
    "summary",
    "sweep",
    "to_dataframe",
]

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Optional[Mapping[str, Any]]


def bundled_scenario(name: str) -> str:
    """The path of a bundled scenario file, e.g. ``bundled_scenario("flow.toml")``."""
    return os.fspath(_lanegame.bundled_scenario(name))


def _literal(field: str, value: Any) -> str:
    """A Python value as the command line's ``--set`` takes it (a TOML literal)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(json.dumps(v) if isinstance(v, str) else _literal(field, v) for v in value) + "]"
    raise ValueError(f"set: field `{field}`: {value!r} is a {type(value).__name__}, expected a bool, number, string or list")


def _pairs(overrides: Overrides) -> List[Tuple[str, str]]:
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise ValueError(f"set: expected a dict of FIELD: VALUE, not a {type(overrides).__name__}")
    return [(str(k), _literal(str(k), v)) for k, v in overrides.items()]


def _set_args(overrides: Overrides) -> List[str]:
    args: List[str] = []
    for k, v in _pairs(overrides):
        args += ["--set", f"{k}={v}"]
    return args


def _option(name: str, value: Any) -> List[str]:
    if value is None:
        return []
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    elif isinstance(value, os.PathLike):
        value = os.fspath(value)
    return [name, str(value)]


def _cli(argv: Sequence[str]) -> Tuple[int, Optional[str]]:
    code, out = _lanegame.cli([str(a) for a in argv])
    return code, (os.fspath(out) if out is not None else None)


def _read_json(path: PathLike) -> Any:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def run(
    scenario: Optional[PathLike] = None,
    strategy: str = "adaptive",
    seed: int = 0,
    backend: str = "sumo",
    set: Overrides = None,
    out: Optional[PathLike] = None,
    trace: bool = False,
) -> Dict[str, Any]:
    """One run, as ``lanegame run``: the run record as a dict.

    ``scenario`` defaults to the bundled ``paper.toml``; ``strategy`` is nominal, adaptive,
    robust or sumo; ``backend`` sumo or kinematic; ``set`` overrides scenario fields. With
    ``out`` the record (and, with ``trace``, the trace) is written into that folder under the
    command line's name; without it nothing is kept.
    """
    if trace and out is None:
        raise ValueError("trace: a trace is written beside the record; give out=, the folder to keep them in")
    argv = ["run", "--strategy", strategy, "--seed", seed, "--backend", backend, "--quiet"]
    argv += _option("--scenario", scenario) + _set_args(set) + (["--trace"] if trace else [])
    if out is not None:
        _, record = _cli(argv + ["--out", os.fspath(out)])
        return _read_json(record)
    with tempfile.TemporaryDirectory(prefix="lanegame-run-") as folder:
        _, record = _cli(argv + ["--record", os.path.join(folder, "record.json")])
        return _read_json(record)


def compare(
    scenario: Optional[PathLike] = None,
    strategies: Optional[Sequence[str]] = None,
    seeds: int = 100,
    backend: str = "sumo",
    set: Overrides = None,
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    trace_seeds: Optional[Sequence[int]] = None,
    run_timeout: Optional[float] = None,
) -> Dict[str, Any]:
    """Every strategy on one scenario over seeds ``0 .. seeds-1``, as ``lanegame compare``
    (which prints its table and writes its report): the report's summary as a dict.

    ``out`` defaults to the command line's ``out/compare/<scenario>-<backend>``; a folder
    already holding some of the runs resumes.
    """
    argv = ["compare", "--seeds", seeds, "--backend", backend]
    argv += _option("--scenario", scenario) + _option("--strategies", strategies) + _set_args(set)
    argv += _option("--out", out) + _option("--jobs", jobs) + _option("--trace-seeds", trace_seeds)
    argv += _option("--run-timeout", run_timeout)
    code, folder = _cli(argv)
    _warn_failed(code, folder)
    return summary(os.path.join(folder, "runs"))


def sweep(
    sweep_file: Optional[PathLike] = None,
    scenario: Optional[PathLike] = None,
    strategies: Optional[Sequence[str]] = None,
    seeds: Optional[int] = None,
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    backend: Optional[str] = None,
    out: PathLike = "out/sweep",
    jobs: Optional[int] = None,
    shard: Optional[str] = None,
    trace_seeds: Optional[Sequence[int]] = None,
    run_timeout: Optional[float] = None,
) -> Dict[str, Any]:
    """A grid over scenario fields x strategy x seed, as ``lanegame sweep`` (resumable): the
    summary of every record under ``out`` as a dict.

    Either a sweep file, or the sweep described by ``scenario``, ``strategies``, ``seeds``
    (``0 .. seeds-1``), ``grid`` (field -> values) and ``backend``.
    """
    argv: List[Any] = ["sweep"] + ([os.fspath(sweep_file)] if sweep_file is not None else [])
    argv += _option("--scenario", scenario) + _option("--strategies", strategies) + _option("--seeds", seeds)
    for field, values in (grid or {}).items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            values = [values]
        argv += ["--grid", f"{field}=" + ",".join(_literal(field, v) for v in values)]
    argv += _option("--backend", backend) + ["--out", os.fspath(out)] + _option("--jobs", jobs)
    argv += _option("--shard", shard) + _option("--trace-seeds", trace_seeds) + _option("--run-timeout", run_timeout)
    code, folder = _cli(argv)
    _warn_failed(code, folder)
    return summary(folder)


def _warn_failed(code: int, folder: Optional[str]) -> None:
    if code != 0:
        warnings.warn(f"some runs under {folder} failed (exit code {code}); each failed record says why, and the summary counts them", RuntimeWarning, stacklevel=3)


def _paths(path_or_paths: Union[PathLike, Sequence[PathLike]]) -> List[str]:
    if isinstance(path_or_paths, (str, os.PathLike)):
        return [os.fspath(path_or_paths)]
    return [os.fspath(p) for p in path_or_paths]


def load_records(path: Union[PathLike, Sequence[PathLike]]) -> List[Dict[str, Any]]:
    """The run records in a file or under a folder (searched recursively), or under each of
    several, in file-name order, as dicts (files that are not records are skipped, as
    ``lanegame report`` skips them)."""
    return json.loads(_lanegame.load_records(_paths(path)))


def summary(path: Union[PathLike, Sequence[PathLike]]) -> Dict[str, Any]:
    """The report's summary (``summary.json``) of the records under ``path``, as a dict."""
    return json.loads(_lanegame.summary(_paths(path)))


def to_dataframe(records_or_path: Union[PathLike, Sequence[PathLike], Sequence[Mapping[str, Any]]]) -> Any:
    """A pandas DataFrame with one row per run, the columns of ``runs.csv``, from record
    files or folders, or from records as :func:`run` and :func:`load_records` return them."""
    import pandas

    items = records_or_path
    if not isinstance(items, (str, os.PathLike)) and len(items) > 0 and all(isinstance(r, Mapping) for r in items):
        with tempfile.TemporaryDirectory(prefix="lanegame-records-") as folder:
            for i, record in enumerate(items):
                with open(Path(folder) / f"record{i:06d}.json", "w", encoding="utf-8") as f:
                    json.dump(record, f)
            return pandas.read_csv(io.StringIO(_lanegame.runs_csv([folder])))
    return pandas.read_csv(io.StringIO(_lanegame.runs_csv(_paths(items))))


class Planner:
    """The co-simulation loop's decision, for an ego driven from a user's own loop.

    Call :meth:`decide` once per decision period (:attr:`decision_period_s`) with the ego and
    the vehicles around it, each a dict with ``x``, ``y`` (m), ``heading`` (rad),
    ``speed`` (m/s), ``length``, ``width`` (m), and for a neighbour its ``id`` (and
    optionally ``signalling``, its turn signal; ``lane`` is accepted and not used).
    Coordinates are the road frame: ``x`` along the road, ``y`` across it from the road's
    right edge, heading relative to the road direction. The planner keeps a belief over
    each neighbour from one call to the next (:attr:`belief`); vehicles beyond the
    scenario's sensors are left out, as the loop's sensors leave them out.

    ``scenario`` (default: the bundled ``flow.toml``) gives the configuration, the target
    lane and the road (its ``[road]`` lanes and width); ``road`` replaces the road with one
    as a record's ``outcome["road"]`` holds it (a SUMO run's).
    """

    def __init__(
        self,
        scenario: Optional[PathLike] = None,
        strategy: str = "adaptive",
        set: Overrides = None,
        road: Optional[Mapping[str, Any]] = None,
    ) -> None:
        path = os.fspath(scenario) if scenario is not None else bundled_scenario("flow.toml")
        self._inner = _lanegame.Planner(path, strategy, _pairs(set), json.dumps(road) if road is not None else None)

    def decide(self, time_s: float, ego: Mapping[str, Any], neighbours: Iterable[Mapping[str, Any]] = ()) -> Dict[str, Any]:
        """Decide at ``time_s``: the action's name (``action``), its ``acceleration`` (m/s^2)
        and ``steering`` (rad), whether a guard (leader or follower) overruled the tree (``guarded``),
        the neighbours decided among, and the plan as a trace's decision holds it."""
        if not isinstance(ego, Mapping):
            raise ValueError(f"ego: expected a dict, not a {type(ego).__name__}")
        others = list(neighbours)
        for i, n in enumerate(others):
            if not isinstance(n, Mapping):
                raise ValueError(f"neighbours[{i}]: expected a dict, not a {type(n).__name__}")
        try:
            time = float(time_s)
        except (TypeError, ValueError):
            raise ValueError(f"time_s: expected a number, not {time_s!r}") from None
        return json.loads(self._inner.decide_json(time, dict(ego), [dict(n) for n in others]))

    @property
    def belief(self) -> Dict[str, float]:
        """The belief over each vehicle in sight: id -> P0 (the probability it is level-0)."""
        return dict(self._inner.belief)

    @property
    def decision_period_s(self) -> float:
        """How often :meth:`decide` is called (s)."""
        return self._inner.decision_period_s

    @property
    def road(self) -> Dict[str, Any]:
        """The road the planner plans on."""
        return json.loads(self._inner.road_json)

    def reset(self) -> None:
        """Forget every belief and observation (a new ego, or a gap in the calls)."""
        self._inner.reset()


# `gymnasium.make("lanegame/LaneChange-v0")` works once `lanegame.gym` is imported; here too
# when gymnasium already is (importing it only for this would slow every child run down).
if "gymnasium" in sys.modules:
    from .gym import register as _register

    _register()
