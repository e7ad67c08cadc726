"""Command line of pneumatic_gym.

* ``pneumatic-servo bench [...]``: the WILC-vs-PPO benchmark (``benchmarks.wilc_vs_ppo``; see
  ``pneumatic-servo bench --help``).
* ``pneumatic-servo demo``: a few trials of the env under a PID, per-trial RMS.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def demo(trials: int, seed: int) -> int:
    """Run ``trials`` episodes of PneumaticServo-v0 under a fixed PID; print per-trial RMS."""
    import gymnasium as gym
    import numpy as np

    import pneumatic_gym  # noqa: F401
    from agents.pid import PID

    env = gym.make("PneumaticServo-v0")
    u = env.unwrapped
    # gains from a small grid on the default plant (kp 30..240, ki 0..1000, kd 0..3)
    pid = PID(kp=30.0, ki=1000.0, kd=3.0, dt=u.dt)
    print(
        f"PneumaticServo-v0: {u.n_steps} steps of {u.dt * 1e3:g} ms per trial, "
        f"PID kp=30 /m, ki=1000 /(m s), kd=3 s/m"
    )
    print(f"{'trial':>5}  {'rms_true [mm]':>13}  {'rms_meas [mm]':>13}  {'wall [s]':>8}")
    for k in range(trials):
        _, info = env.reset(seed=seed + k)
        pid.reset(1)
        t0 = time.perf_counter()
        while True:
            e = np.array([info["y_ref"] - info["y_meas"]])
            _obs, _, terminated, truncated, info = env.step(pid(e).astype(np.float32))
            if terminated or truncated:
                break
        print(
            f"{k + 1:>5}  {info['rms_true'] * 1e3:>13.4f}  {info['rms_meas'] * 1e3:>13.4f}  "
            f"{time.perf_counter() - t0:>8.2f}"
        )
    env.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="pneumatic-servo",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_demo = sub.add_parser("demo", help="a few trials of the env under a PID, per-trial RMS")
    p_demo.add_argument("--trials", type=_positive_int, default=3, help="number of trials (3)")
    p_demo.add_argument("--seed", type=int, default=0, help="seed of the first trial (0)")
    sub.add_parser(
        "bench",
        add_help=False,
        help="WILC vs PPO and the baselines (see: pneumatic-servo bench --help)",
    )
    args, rest = parser.parse_known_args(argv)
    if args.command == "bench":
        from benchmarks.wilc_vs_ppo import main as bench

        return bench(rest)
    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.command == "demo":
        return demo(args.trials, args.seed)
    return 2  # pragma: no cover - argparse rejects unknown commands


if __name__ == "__main__":
    sys.exit(main())
