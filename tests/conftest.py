"""Shared fixtures and skip markers of the test suite.

Optional extras are skipped per test, never per module: ``requires_sb3`` / ``requires_ray`` mark
the tests that need them, so the rest of a module still runs without the extra.
"""

from __future__ import annotations

import os

# The suite runs several CPU-bound processes per core (xdist workers, process pools, Ray
# workers). GNU OpenMP's idle threads spin by default, which under that oversubscription made
# the Ray and SIGKILL tests 3-10x slower (tests/test_executor.py + tests/test_faults.py on 2
# workers: 295 s, 107 s with this). Set before any OpenMP runtime loads; children inherit it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import contextlib
import dataclasses
import importlib.util
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from agents.core.agent import EpisodicAgent, TrialRecord
from agents.core.rig import TruthAccessError
from pneumatic_gym.config import TrialConfig

#: the rl extra is installed
HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None
requires_sb3 = pytest.mark.skipif(
    not HAS_SB3,
    reason="needs the rl extra (stable-baselines3, torch)",
)
requires_zoo = pytest.mark.skipif(
    importlib.util.find_spec("rl_zoo3") is None, reason="needs rl_zoo3 (the test extra)"
)
requires_moviepy = pytest.mark.skipif(
    importlib.util.find_spec("moviepy") is None, reason="needs moviepy (the test extra)"
)
requires_ray = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None, reason="needs the distributed extra (ray)"
)


@pytest.fixture(scope="session")
def zn():
    """The Ziegler-Nichols tuning of the default task, seed 0 (≈ 0.7 s: once per session)."""
    from agents.controllers.pid import ziegler_nichols

    return ziegler_nichols()


def descendants(pid: int) -> set[int]:
    """PIDs whose parent chain leads to ``pid`` (Linux /proc)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
                parents[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
    out: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {c for c, p in parents.items() if p in frontier} - out
        out |= frontier
    return out


def alive(pid: int) -> bool:
    """Whether process ``pid`` runs (not gone, not a zombie)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


class _StepCount:
    steps = 0


@contextlib.contextmanager
def count_env_steps() -> Iterator[_StepCount]:
    """Count every env step the native envs take inside the block (single: 1 per step, vector:
    its number of plants), independently of any rig's counter."""
    from pneumatic_gym.env import PneumaticServoEnv
    from pneumatic_gym.vector_env import PneumaticServoVectorEnv

    count = _StepCount()
    single, vector = PneumaticServoEnv.step, PneumaticServoVectorEnv.step

    def step_single(self, action):  # type: ignore[no-untyped-def]
        count.steps += 1
        return single(self, action)

    def step_vector(self, actions):  # type: ignore[no-untyped-def]
        count.steps += self.num_envs
        return vector(self, actions)

    PneumaticServoEnv.step = step_single  # type: ignore[method-assign]
    PneumaticServoVectorEnv.step = step_vector  # type: ignore[method-assign]
    try:
        yield count
    finally:
        PneumaticServoEnv.step = single  # type: ignore[method-assign]
        PneumaticServoVectorEnv.step = vector  # type: ignore[method-assign]


#: the plant-describing fields of a TrialConfig
PLANT_FIELDS = frozenset({"params", "sensor", "disturbance", "randomize"})
#: the modules allowed to read them: the simulator itself, the rig (its datasheet), copies
ALLOWED = ("pneumatic_gym", "agents.core.rig", "dataclasses", "copy", "pickle", "copyreg")


@dataclasses.dataclass(frozen=True, eq=False)
class PoisonedConfig(TrialConfig):
    """A trial configuration whose plant only the simulator and the rig's datasheet may read:
    any other reader (a builder that got hold of the configuration) raises."""

    def __getattribute__(self, name: str) -> Any:
        if name in PLANT_FIELDS:
            caller = sys._getframe(1).f_globals.get("__name__", "")
            if not caller.startswith(ALLOWED):
                raise TruthAccessError(f"{caller} read TrialConfig.{name}")
        return object.__getattribute__(self, name)


POISONED = PoisonedConfig(duration=0.512, reference_kwargs={"frequency": 2.0, "amplitude": 0.02})


class Watching(EpisodicAgent):
    """Wraps an agent and records every info key and record field it is shown."""

    def __init__(self, inner: EpisodicAgent) -> None:
        self.inner, self.name = inner, inner.name
        self.keys: set[str] = set()
        self.records: list[TrialRecord] = []

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        self.inner.begin_trial(batch, n_steps, dt)

    def act(self, obs: np.ndarray, info: Any) -> np.ndarray:
        self.keys |= set(info)
        return self.inner.act(obs, info)

    def end_trial(self, record: TrialRecord) -> None:
        self.records.append(record)
        self.inner.end_trial(record)

    def efforts(self) -> dict[str, np.ndarray]:
        return self.inner.efforts()
