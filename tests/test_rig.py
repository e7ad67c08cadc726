"""The rig: a method meets the plant only through it; it counts and withholds as documented.
(Every registered row is built on a configuration that raises when anything outside the
simulator reads its plant, and evaluated through an agent wrapper that records what it is
shown, in ``tests/test_registry.py``'s contract test; the trap is tested here.)"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import pickle
from typing import Any

import numpy as np
import pytest
from conftest import PoisonedConfig, Watching, count_env_steps

from agents import methods
from agents.core.agent import EpisodicAgent, rollout
from agents.core.rig import TRUTH_KEYS, Datasheet, Rig, TruthAccessError, as_rig
from pneumatic_gym.config import TrialConfig

SHORT = TrialConfig(duration=0.512, reference_kwargs={"frequency": 2.0, "amplitude": 0.02})
HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None
POISONED = PoisonedConfig(duration=0.512, reference_kwargs={"frequency": 2.0, "amplitude": 0.02})


def test_the_poisoned_configuration_catches_a_reader() -> None:
    """The trap works: a reader outside the simulator raises; the simulator runs; the oracle,
    which declares model access, trips it."""
    with pytest.raises(TruthAccessError, match=r"read TrialConfig\.params"):
        _ = POISONED.params
    assert POISONED.fingerprint() == SHORT.fingerprint()
    hist = rollout(POISONED, Watching(methods.get("zn-pid").build(SHORT).agent), 1)
    assert hist.rms_true is not None
    oracle = methods.get("oracle")
    with pytest.raises(TruthAccessError):
        oracle.build(POISONED, oracle.config(oracle_iterations=1, oracle_spacing=64))


def test_a_rig_withholds_counts_and_refuses() -> None:
    rig = Rig(SHORT, name="short")
    venv = rig.vector_env(3)
    _, info = venv.reset(seed=0)
    assert not set(info) & (TRUTH_KEYS | {"_" + k for k in TRUTH_KEYS})
    with count_env_steps() as taken:
        for _ in range(SHORT.n_steps):
            *_, info = venv.step(np.zeros((3, 1)))
    assert "rms_meas" in info and "rms_true" not in info
    assert rig.env_steps == taken.steps == 3 * SHORT.n_steps
    assert venv.unwrapped is venv  # the plant behind it is not reachable
    for name in ("params", "sensor", "disturbance", "randomize", "substeps", "truth"):
        with pytest.raises(TruthAccessError):
            getattr(rig, name)
    with pytest.raises(TruthAccessError, match="sensor"):
        rig.replace(sensor={"noise_std": 0.0})  # an experiment does not switch the noise off
    with pytest.raises(TruthAccessError, match="num_threads only"):
        rig.vector_env(2, config=SHORT)
    with pytest.raises(AttributeError):
        _ = rig.no_such_thing  # an ordinary attribute error stays one
    # another experiment on the same rig counts on the same counter
    step = rig.replace(reference=np.full(101, 0.1), reference_kwargs=None)
    env = step.env()
    env.reset(seed=0)
    env.step(np.zeros(1))
    assert rig.env_steps == 3 * SHORT.n_steps + 1
    # a copy in a worker process counts afresh (what it ran is returned and charged)
    assert pickle.loads(pickle.dumps(rig)).env_steps == 0
    rig.charge(5, "a worker's runs")
    assert rig.env_steps == 3 * SHORT.n_steps + 6 and rig.charges == [("a worker's runs", 5)]
    with pytest.raises(ValueError, match="steps"):
        rig.charge(-1, "nothing")


def test_model_access_gives_the_truth() -> None:
    rig = as_rig(SHORT, model_access=True)
    assert rig.truth is SHORT
    venv = rig.vector_env(1)
    _, info = venv.reset(seed=0)
    assert "y_true" in info


def test_the_datasheet_states_the_catalogue_not_the_plant() -> None:
    task = SHORT.replace(params={"cylinder": {"mass": 5.0}}, sensor={"noise_std": 5e-5})
    sheet = Rig(task).datasheet
    c = task.params.cylinder
    assert (sheet.area_a, sheet.area_b) == (c.A_a, c.A_b)
    assert sheet.position_noise_std == 5e-5
    names = {f.name for f in dataclasses.fields(Datasheet)}
    assert not names & {"mass", "viscous", "coulomb", "stribeck_velocity", "tau", "k_v"}
    assert sheet.to_dict()["bore"] == c.bore
    # the ratings are the task's limits, and the whole sheet is plain JSON
    assert sheet.ratings == task.limits
    assert json.loads(json.dumps(sheet.to_dict()))["ratings"]["max_speed"] == task.limits.max_speed


def test_a_builder_that_misstates_its_steps_is_refused() -> None:
    from agents.core import registry
    from agents.core.settings import MethodConfig

    @dataclasses.dataclass(frozen=True)
    class Cfg(MethodConfig):
        pass

    def build(ctx: Any, cfg: Any) -> registry.Built:
        hist = rollout(ctx.rig, methods.get("zn-pid").build(SHORT).agent, 1)
        return registry.Built(_Fixed(), hist.env_steps - 1)

    class _Fixed(EpisodicAgent):
        name = "fixed"

        def act(self, obs: np.ndarray, info: Any) -> np.ndarray:
            return np.zeros(len(obs))

    spec = registry.MethodSpec("misstated", "test", Cfg, build)
    row = registry._row(spec, None, "misstated")
    with pytest.raises(RuntimeError, match="states 511 env steps, its rig counted 512"):
        row.build(SHORT)


def test_selection_reads_the_sensor_not_the_truth() -> None:
    """The grid PID's table is the measured RMS of its runs (rerun with the truth: the same
    runs' rms_meas to the bit, and not their rms_true), and it picks the smallest."""
    from agents.controllers.pid import PIDAgent, grid_search_pid

    kp = (10.0, 20.0, 40.0)
    g = grid_search_pid(SHORT, kp=kp, ki=(1000.0,), kd=(1.5,), seed=3)
    assert all(set(r) == {"kp", "ki", "kd", "rms_meas"} for r in g.table)
    same = rollout(SHORT, PIDAgent(np.array(kp), 1000.0, 1.5), 1, batch=3, seed=3)
    table = np.array([r["rms_meas"] for r in g.table])
    np.testing.assert_array_equal(table, same.rms_meas[0])
    assert np.all(table != same.rms_true[0])
    assert g.kp == kp[int(np.argmin(same.rms_meas[0]))]
