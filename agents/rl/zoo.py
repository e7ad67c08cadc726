"""rl_zoo3 hyperparameters for PneumaticServo-v0: the benchmark's PPO settings, in the zoo's form.

    python -m rl_zoo3.train --algo ppo --env PneumaticServo-v0 --gym-packages pneumatic_gym \\
        -conf agents.rl.zoo

rl_zoo3 reads ``hyperparams`` from this module (``-conf`` takes a Python module path as well as a
YAML file); ``python -m agents.rl.zoo`` prints the same as YAML for a file of your own. The values
come from :class:`~agents.rl.configs.PPOConfig`, the one place the project's PPO defaults are
written, so the zoo trains what ``pneumatic-servo bench --methods ppo`` trains: observation and
reward normalization (rewards here are large squared errors; without it the value loss is huge),
the MLP, exploration and discount of ``PPOConfig``. The project's policy-IO options (trial
memory, preview, action repeat: :mod:`agents.rl.io`) and its staggered trials are not
expressible as a zoo entry: the zoo's separate envs start their episodes together, so the
entry has the layout the search ran with, :data:`~agents.rl.configs.SEARCH_LAYOUT` (8 envs in
phase × 256 steps per update), and only the bare-env configuration is exported.
"""

from __future__ import annotations

import sys
from typing import Any

from agents.rl.configs import SEARCH_LAYOUT, PPOConfig, RLIOConfig

__all__ = ["hyperparams", "zoo_entry"]


def zoo_entry(config: PPOConfig | None = None) -> dict[str, Any]:
    """One rl_zoo3 hyperparameter entry from a :class:`PPOConfig` (the activation as the torch
    class). The zoo trains on the bare env, so the config's policy IO (``rl_*``: preview, trial
    memory, action repeat, velocity filter) must be the defaults: ValueError otherwise.

    Args:
        config: the PPO settings (None: the default :class:`PPOConfig` in the search's
            layout); the discount is set for the default sample time, 1 ms.

    Returns:
        The entry: ``n_envs``, ``n_timesteps``, ``policy``, ``normalize`` and SB3's PPO keyword
        arguments.

    Raises:
        ValueError: a policy-IO setting (``rl_*``) differs from its default, or the config
            staggers its plants' trials (the zoo's envs run in phase).
    """
    import torch.nn as nn

    cfg = PPOConfig(**SEARCH_LAYOUT) if config is None else config
    if cfg.ppo_stagger:
        raise ValueError("rl_zoo3's envs run in phase: give a config with ppo_stagger=False")
    io_default = RLIOConfig().to_dict()
    changed = [k for k, v in io_default.items() if cfg.to_dict()[k] != v]
    if changed:
        raise ValueError(
            f"rl_zoo3 trains on the bare env; these options need agents.rl.sb3: {changed}"
        )
    kw = cfg.sb3_kwargs()
    kw["policy_kwargs"] = dict(kw["policy_kwargs"])
    kw["policy_kwargs"]["activation_fn"] = {"tanh": nn.Tanh, "relu": nn.ReLU}[cfg.ppo_activation]
    return {
        "n_envs": cfg.ppo_envs,
        "n_timesteps": cfg.ppo_steps,
        "policy": "MlpPolicy",
        "normalize": {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0},
        **{k: v for k, v in kw.items() if k != "policy_kwargs"},
        "policy_kwargs": dict(kw["policy_kwargs"]),
    }


#: what rl_zoo3 reads: one entry per env id
hyperparams: dict[str, dict[str, Any]] = {"PneumaticServo-v0": zoo_entry()}


def to_yaml() -> str:
    """:data:`hyperparams` as rl_zoo3 YAML (``policy_kwargs`` and ``normalize`` as the zoo's
    Python-expression strings)."""
    lines = []
    for env_id, entry in hyperparams.items():
        lines.append(f"{env_id}:")
        for key, value in entry.items():
            if isinstance(value, dict):
                args = ", ".join(
                    f"{k}=nn.{v.__name__}" if isinstance(v, type) else f"{k}={v!r}"
                    for k, v in value.items()
                )
                value = f'"dict({args})"'
            lines.append(f"  {key}: {value}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.stdout.write(to_yaml())
