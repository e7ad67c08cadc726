"""PPO training throughput of the project's recipe against plain stable-baselines3 PPO with the
same settings, in one run: env steps per second of training, each case a fresh process with
torch on one thread, the cases run one after another and repeated (``--repeats``) so the
machine's load is shared between them. Needs the ``rl`` extra.

The cases (the project's PPO settings, ``PPOConfig``'s defaults: its plants, rollout, minibatch,
epochs, gSDE and network):

* ``sb3-pendulum``: plain SB3 PPO on Gymnasium's ``Pendulum-v1`` (``make_vec_env``, as many
  envs and the same rollout as the project trains);
* ``sb3-pendulum-search``: the same in the layout of PPO's search
  (:data:`~agents.rl.configs.SEARCH_LAYOUT`: 8 envs, rollout 256);
* ``sb3-servo``: plain SB3 PPO on ``PneumaticServo-v0`` (``make_vec_env``, one policy step per
  env step);
* ``project``: :func:`agents.rl.ppo.train_ppo` on the default task, as the ``ppo`` row trains
  (policy IO, action repeat, normalization, staggered trials, evaluation during training);
* ``project-no-eval``: the same without the evaluations during training;
* ``baseline`` (with ``--baseline-src``): ``train_ppo`` with its defaults from another source
  tree, e.g. a checkout of an earlier commit, so a speed-up is measured against it in the
  same run; ``--baseline-label`` names it in the JSON.

Every training also records ``update_s``, its wall time inside SB3's ``PPO.train`` (the
epochs over the rollout buffer), so ``env_steps / update_s`` is the speed the training would
have with a rollout that cost nothing: the ceiling of any faster rollout at the same settings.
``--cases`` runs a subset of the cases.

With ``--profile`` the first ``project-no-eval`` training also records the cProfile's top
functions by own time, which says where a training step's time goes.

    python -m benchmarks.rl_throughput --out benchmarks/figures/speed/rl_throughput.json
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

from agents.core.io import write_json

CASES = ("sb3-pendulum", "sb3-pendulum-search", "sb3-servo", "project", "project-no-eval")
#: the case of ``--baseline-src`` (another source tree's ``train_ppo``)
BASELINE = "baseline"

CHILD = """
import cProfile, io, json, pstats, sys, time
case, steps, seed, profile = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "1"
import torch
torch.set_num_threads(1)
import stable_baselines3
from agents.rl.ppo import PPO_DEFAULTS, train_ppo
update = [0.0]  # wall time inside PPO.train, the update, every case alike
_train = stable_baselines3.PPO.train
def _timed_train(self):
    t = time.perf_counter()
    _train(self)
    update[0] += time.perf_counter() - t
stable_baselines3.PPO.train = _timed_train
prof = cProfile.Profile() if profile else None
if case.startswith("project") or case == "baseline":
    every = 10**6 if case == "project-no-eval" else None
    if prof: prof.enable()
    r = train_ppo(total_steps=steps, seed=seed, eval_every_trials=every)
    if prof: prof.disable()
    out = {"env_steps": r.env_steps, "wall_s": r.wall_time, "eval_steps": r.eval_steps,
           "curve": r.curve}
else:
    import gymnasium as gym
    import pneumatic_gym  # registers PneumaticServo-v0
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    env_id = "PneumaticServo-v0" if case == "sb3-servo" else "Pendulum-v1"
    from agents.rl.configs import SEARCH_LAYOUT, PPOConfig
    hp = dict(PPO_DEFAULTS)
    n_envs = PPOConfig().ppo_envs
    if case == "sb3-pendulum-search":  # the search's layout: 8 envs x 256
        n_envs, hp["n_steps"] = SEARCH_LAYOUT["ppo_envs"], SEARCH_LAYOUT["ppo_rollout"]
    hp["policy_kwargs"] = dict(hp["policy_kwargs"])
    act = hp["policy_kwargs"]["activation_fn"]
    hp["policy_kwargs"]["activation_fn"] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[act]
    model = PPO("MlpPolicy", make_vec_env(env_id, n_envs=n_envs, seed=seed), seed=seed,
                device="cpu", verbose=0, **hp)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    out = {"env_steps": int(model.num_timesteps), "wall_s": time.perf_counter() - t0,
           "n_envs": n_envs, "n_steps": hp["n_steps"]}
out["update_s"] = update[0]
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


#: an untimed child that compiles the env's kernels into a tree's on-disk cache first, so no
#: case's timing holds numba's compilation
WARM = """
from agents.rl.ppo import train_ppo
train_ppo(total_steps=256, n_envs=2, seed=0, eval_every_trials=10**6)
"""


def _child(code: str, args: list[str], src: Path | None, what: str) -> str:
    """Run ``python -c code *args`` with the project imported from ``src`` (None: this tree)
    and return its standard output.

    Args:
        code: the child's program.
        args: its arguments.
        src: the source tree the child imports the project from (first on its path, and its
            working directory; None: this one).
        what: the child's name in the error.

    Raises:
        RuntimeError: the child failed.
    """
    env = None
    if src is not None:
        extra = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(src), *extra]))
    proc = subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        check=False,
        env=env,
        cwd=src or None,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {proc.returncode}): {proc.stderr[-800:]}")
    return proc.stdout


def warm(src: Path | None = None) -> None:
    """Run :data:`WARM` once with the project imported from ``src`` (None: this tree).

    Args:
        src: the source tree (as for :func:`run_case`).

    Raises:
        RuntimeError: the warm-up failed.
    """
    _child(WARM, [], src, "warm-up")


def run_case(
    case: str, steps: int, seed: int, profile: bool = False, src: Path | None = None
) -> dict[str, object]:
    """One training of ``case`` in a fresh process.

    Args:
        case: one of :data:`CASES`, or :data:`BASELINE`.
        steps: training env steps.
        seed: the training seed.
        profile: also return the cProfile's top functions (the project's cases only).
        src: the source tree the child imports the project from (first on its path; None:
            this one).

    Returns:
        ``env_steps``, ``wall_s`` [s], ``update_s`` [s] (inside ``PPO.train``), ``steps_per_s``
        (and ``eval_steps``, ``profile``).

    Raises:
        RuntimeError: the training failed.
    """
    args = [case, str(steps), str(seed), "1" if profile else "0"]
    stdout = _child(CHILD, args, src, f"{case}: training")
    out = json.loads(stdout.strip().splitlines()[-1])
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
    ap.add_argument(
        "--cases",
        default=",".join(CASES),
        help=f"comma-separated cases to run, of {', '.join(CASES)} (all)",
    )
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    ap.add_argument(
        "--baseline-src",
        type=Path,
        default=None,
        help="a source tree (e.g. a checkout of an earlier commit) whose train_ppo defaults are "
        "timed as the case 'baseline'",
    )
    ap.add_argument(
        "--baseline-label", default="", help="what --baseline-src is, recorded in the JSON"
    )
    args = ap.parse_args(argv)
    if args.steps < 2048 or args.repeats < 1:
        ap.error("--steps must be ≥ 2048 and --repeats ≥ 1")
    chosen = [c.strip() for c in args.cases.split(",") if c.strip()]
    unknown = sorted(set(chosen) - set(CASES))
    if unknown or not chosen:
        ap.error(f"--cases: unknown {unknown or 'empty list'}; choose from {', '.join(CASES)}")
    src = args.baseline_src
    if src is not None and not (src / "agents" / "rl" / "ppo.py").is_file():
        ap.error(
            f"--baseline-src {src} holds no agents/rl/ppo.py (not a source tree of this project)"
        )
    if args.out is not None and args.out.exists():
        ap.error(f"--out {args.out} exists: choose another file or remove it")
    cases = (*chosen, BASELINE) if src is not None else tuple(chosen)
    warm()
    if src is not None:
        warm(src.resolve())
    runs: dict[str, list[dict[str, object]]] = {c: [] for c in cases}
    for rep in range(args.repeats):
        for case in cases:
            prof = args.profile and rep == 0 and case == "project-no-eval"
            tree = src.resolve() if case == BASELINE and src is not None else None
            r = run_case(case, args.steps, rep, profile=prof, src=tree)
            runs[case].append(r)
            print(f"{case} #{rep}: {r['steps_per_s']:.0f} env steps/s", flush=True)
    med = {c: statistics.median(float(r["steps_per_s"]) for r in rs) for c, rs in runs.items()}
    ceil = {
        c: statistics.median(float(r["env_steps"]) / float(r["update_s"]) for r in rs)
        for c, rs in runs.items()
    }
    ref = cases[0]
    print(f"| case | env steps/s (median) | against {ref} | update-only ceiling (median) |")
    print("|---|---:|---:|---:|")
    for c in cases:
        print(f"| {c} | {med[c]:.0f} | {med[c] / med[ref]:.2f} | {ceil[c]:.0f} |")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        doc = {"argv": argv, "steps": args.steps, "repeats": args.repeats, "median": med,
               "update_ceiling": ceil, "runs": runs}  # fmt: skip
        if src is not None:
            doc["baseline"] = args.baseline_label or "another source tree"
        write_json(args.out, doc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
