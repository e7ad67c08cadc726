"""PPO training throughput of the project's recipe against plain stable-baselines3 PPO with the
same settings, in one run: env steps per second of training, each case a fresh process with
torch on one thread, the cases run one after another and repeated (``--repeats``) so the
machine's load is shared between them. Needs the ``rl`` extra.

The cases (8 envs each, the project's searched PPO settings ``PPO_DEFAULTS``):

* ``sb3-pendulum``: plain SB3 PPO on Gymnasium's ``Pendulum-v1`` (``make_vec_env``);
* ``sb3-servo``: plain SB3 PPO on ``PneumaticServo-v0`` (``make_vec_env``, one policy step per
  env step);
* ``project``: :func:`agents.rl.ppo.train_ppo` on the default task, as the ``ppo`` row trains
  (policy IO, action repeat, normalization, evaluation during training);
* ``project-no-eval``: the same without the evaluations during training.

With ``--profile`` the first ``project-no-eval`` training also records the cProfile's top
functions by own time, which says where a training step's time goes.

    python -m benchmarks.rl_throughput --out benchmarks/figures/speed/rl_throughput.json
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import sys
from pathlib import Path

from agents.core.io import write_json

CASES = ("sb3-pendulum", "sb3-servo", "project", "project-no-eval")

CHILD = """
import cProfile, io, json, pstats, sys, time
case, steps, seed, profile = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "1"
import torch
torch.set_num_threads(1)
from agents.rl.ppo import PPO_DEFAULTS, train_ppo
prof = cProfile.Profile() if profile else None
if case.startswith("project"):
    every = 10**6 if case == "project-no-eval" else None
    if prof: prof.enable()
    r = train_ppo(total_steps=steps, n_envs=8, seed=seed, eval_every_trials=every)
    if prof: prof.disable()
    out = {"env_steps": r.env_steps, "wall_s": r.wall_time, "eval_steps": r.eval_steps}
else:
    import gymnasium as gym
    import pneumatic_gym  # registers PneumaticServo-v0
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    env_id = {"sb3-pendulum": "Pendulum-v1", "sb3-servo": "PneumaticServo-v0"}[case]
    hp = dict(PPO_DEFAULTS)
    hp["policy_kwargs"] = dict(hp["policy_kwargs"])
    act = hp["policy_kwargs"]["activation_fn"]
    hp["policy_kwargs"]["activation_fn"] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[act]
    model = PPO("MlpPolicy", make_vec_env(env_id, n_envs=8, seed=seed), seed=seed,
                device="cpu", verbose=0, **hp)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    out = {"env_steps": int(model.num_timesteps), "wall_s": time.perf_counter() - t0}
if prof:
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(25)
    out["profile"] = buf.getvalue()
print(json.dumps(out))
"""


def scrub(text: str) -> str:
    """A profile's text with every file's folder dropped: a path inside an installed package or
    the standard library from its package on, one inside the repository from its root on (the
    machine's own folders stay out of committed results).

    Args:
        text: pstats' output.

    Returns:
        The same text with shorter paths.
    """
    root = re.escape(str(Path.cwd()) + "/")
    text = re.sub(root, "", text)
    return re.sub(r"/[^\s:()]*/(?:site-packages|python3\.\d+)/", "", text)


def run_case(case: str, steps: int, seed: int, profile: bool = False) -> dict[str, object]:
    """One training of ``case`` in a fresh process.

    Args:
        case: one of :data:`CASES`.
        steps: training env steps.
        seed: the training seed.
        profile: also return the cProfile's top functions (the project's cases only).

    Returns:
        ``env_steps``, ``wall_s`` [s], ``steps_per_s`` (and ``eval_steps``, ``profile``).

    Raises:
        RuntimeError: the training failed.
    """
    cmd = [sys.executable, "-c", CHILD, case, str(steps), str(seed), "1" if profile else "0"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(
            f"{case}: training failed (exit {proc.returncode}): {proc.stderr[-800:]}"
        )
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["steps_per_s"] = out["env_steps"] / out["wall_s"]
    if "profile" in out:
        out["profile"] = scrub(out["profile"])
    return out


def main(argv: list[str] | None = None) -> int:
    """Run every case ``--repeats`` times (interleaved), print the table, optionally write it.

    Args:
        argv: the command line (None: ``sys.argv``).

    Returns:
        The exit code, 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=40_960, help="env steps per training (40960)")
    ap.add_argument("--repeats", type=int, default=2, help="trainings per case (2)")
    ap.add_argument(
        "--profile", action="store_true", help="profile the first project-no-eval training"
    )
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    args = ap.parse_args(argv)
    if args.steps < 2048 or args.repeats < 1:
        ap.error("--steps must be ≥ 2048 (one rollout of 8 envs) and --repeats ≥ 1")
    runs: dict[str, list[dict[str, object]]] = {c: [] for c in CASES}
    for rep in range(args.repeats):
        for case in CASES:
            prof = args.profile and rep == 0 and case == "project-no-eval"
            r = run_case(case, args.steps, rep, profile=prof)
            runs[case].append(r)
            print(f"{case} #{rep}: {r['steps_per_s']:.0f} env steps/s", flush=True)
    med = {c: statistics.median(float(r["steps_per_s"]) for r in rs) for c, rs in runs.items()}
    print("| case | env steps/s (median) | against sb3-servo | against sb3-pendulum |")
    print("|---|---:|---:|---:|")
    for c in CASES:
        print(
            f"| {c} | {med[c]:.0f} | {med[c] / med['sb3-servo']:.2f} | "
            f"{med[c] / med['sb3-pendulum']:.2f} |"
        )
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_json(
            args.out,
            {"argv": argv, "steps": args.steps, "repeats": args.repeats, "median": med,
             "runs": runs},
        )  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
