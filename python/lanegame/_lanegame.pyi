"""Type stubs of the extension module ``lanegame._lanegame`` (built from python/src)."""

from os import PathLike
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

_Path = Union[str, PathLike[str]]

#: The nine actions' names, by index (the paper's order).
ACTIONS: List[str]

def cli(argv: Sequence[str]) -> Tuple[int, Optional[Path]]:
    """Run a ``lanegame`` command in-process; its exit code and where it wrote its output (the
    record of ``run``, the folder of ``compare`` and ``sweep``). Errors raise; Ctrl-C raises
    ``KeyboardInterrupt`` once the command has stopped."""

def main(argv: Sequence[str]) -> int:
    """The command line (``python -m lanegame``): errors printed on one line, exit code 1."""

def load_records(paths: Sequence[_Path]) -> str:
    """The run records under ``paths`` as JSON text (a list)."""

def runs_csv(paths: Sequence[_Path]) -> str:
    """The run records under ``paths`` as ``runs.csv`` text."""

def summary(paths: Sequence[_Path]) -> str:
    """The report's summary of the records under ``paths``, JSON text."""

def bundled_scenario(name: str) -> Path:
    """The path of a bundled scenario file."""

class Planner:
    """The planner of one ego, with its beliefs (see ``lanegame.Planner``)."""

    def __init__(self, scenario: _Path, strategy: str = "adaptive", overrides: Sequence[Tuple[str, str]] = ..., road_json: Optional[str] = None) -> None: ...
    def decide_json(self, time_s: float, ego: Dict[str, object], neighbours: List[Dict[str, object]]) -> str:
        """The decision as JSON text."""
    @property
    def belief(self) -> Dict[str, float]: ...
    @property
    def decision_period_s(self) -> float: ...
    @property
    def road_json(self) -> str: ...
    def reset(self) -> None: ...

class Simulation:
    """A flow scenario's SUMO run driven one decision at a time (see ``lanegame.gym``)."""

    def __init__(self, scenario: _Path, overrides: Sequence[Tuple[str, str]] = ..., advice: bool = True, neighbours: int = 8) -> None: ...
    def reset(self, seed: int) -> Tuple[List[float], str]:
        """Start a run: the observation and the info (JSON text)."""
    def step(self, action: int) -> Tuple[List[float], float, bool, bool, str]:
        """Hold an action for one decision period: observation, reward, terminated, truncated, info (JSON text)."""
    def close(self) -> None: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def steps_per_decision(self) -> int:
        """Simulation steps per decision period of the running simulation (0 when none runs)."""
