"""The Gymnasium environment ``lanegame/LaneChange-v0``: the ego of a flow scenario in SUMO,
one of the paper's nine actions per decision period.

- **Actions**: ``Discrete(9)``, in the paper's order (``ACTIONS``): maintain, slight_left,
  slight_right, accelerate, decelerate, max_accelerate, max_decelerate, left_accelerate,
  right_accelerate.
- **Observation**: a ``Box`` of ``5 + 6 * neighbours`` floats: the ego's ``y`` (m from the
  road's right edge), heading (rad), speed (m/s), the target lane's centre minus ``y`` and
  the time left (s); then, for the ``neighbours`` nearest sensed vehicles by distance
  (zeros where fewer are in sight): present (1), ``dx``, ``dy``, speed difference, heading,
  and the belief ``P0`` that it is level-0 (aggressive).
- **Reward**: the scenario's reward of the ego's state after the step, its own terms (target
  lane, lane centre, speed against the reference speed, off-road; each a cost), less the
  collision weight when it collides. The planner's progress term is left out (it is measured
  from a point a fixed distance ahead of the ego, the same at every state), and so are the
  safe-zone terms the planner weighs its predictions with.
- ``terminated`` on a collision (either judge), off the road, or the lane change completed;
  ``truncated`` at the time limit, the end of the section, or when SUMO takes the ego out.
- ``info``: ``advice`` (what adaptive, nominal and robust would choose in this observation;
  with ``advice=False`` adaptive only; empty once the run has ended), ``belief``
  (id -> P0), ``time_s``, ``ego``, how the run stands and ``end`` (why it ended, or None).

libsumo runs one simulation per process: run several environments in parallel processes,
``gymnasium.vector.AsyncVectorEnv([lambda: LaneChangeEnv() for _ in range(2)])`` (do not
start SUMO in the parent before it forks them). In one process, ``lanegame.run`` on SUMO is
refused while an environment's simulation is open (``env.close()`` first).
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Mapping, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _lanegame, _pairs, bundled_scenario

__all__ = ["ACTIONS", "ENV_ID", "LaneChangeEnv", "register"]

#: The nine actions, by index (the paper's order).
ACTIONS: Tuple[str, ...] = tuple(_lanegame.ACTIONS)


#: The environment's id in gymnasium's registry.
ENV_ID = "lanegame/LaneChange-v0"

#: The observation space's bound on every feature.
OBSERVATION_BOUND = 1e4


class LaneChangeEnv(gymnasium.Env):
    """The lane change of a flow scenario (default: the bundled ``flow.toml``) as a
    Gymnasium environment; ``set`` overrides scenario fields, ``neighbours`` is how many
    neighbours the observation holds."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        scenario: Optional[os.PathLike] = None,
        set: Optional[Mapping[str, Any]] = None,
        advice: bool = True,
        neighbours: int = 8,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode: {render_mode!r} is not supported (use `lanegame run --gui` to watch a run)")
        path = os.fspath(scenario) if scenario is not None else bundled_scenario("flow.toml")
        self._sim = _lanegame.Simulation(path, _pairs(set), bool(advice), int(neighbours))
        size = self._sim.observation_size
        self.action_space = spaces.Discrete(len(ACTIONS))
        # No feature comes near the bound (distances are within sensor reach, speeds and times
        # far below it); a finite one keeps samplers and checkers meaningful.
        self.observation_space = spaces.Box(low=-OBSERVATION_BOUND, high=OBSERVATION_BOUND, shape=(size,), dtype=np.float64)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Start a run: ``seed`` is SUMO's seed (drawn from the environment's generator when
        not given)."""
        super().reset(seed=seed)
        sumo_seed = seed if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        obs, info = self._sim.reset(int(sumo_seed))
        return np.asarray(obs, dtype=np.float64), json.loads(info)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Hold ``action`` for one decision period."""
        obs, reward, terminated, truncated, info = self._sim.step(int(action))
        return np.asarray(obs, dtype=np.float64), float(reward), bool(terminated), bool(truncated), json.loads(info)

    @property
    def steps_per_decision(self) -> int:
        """SUMO steps per decision period (one :meth:`step`) of the running episode."""
        return self._sim.steps_per_decision

    def close(self) -> None:
        """Close SUMO."""
        self._sim.close()


def register() -> None:
    """Register ``lanegame/LaneChange-v0`` with gymnasium (done when this module is imported)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="lanegame.gym:LaneChangeEnv")


register()
