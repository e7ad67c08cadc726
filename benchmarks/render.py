"""Rendering cost of PneumaticServo-v0 against Pendulum-v1, and a video of a whole trial.

    python -m benchmarks.render [--out benchmarks/figures/render/render.json]

Per-frame time [ms] (median over 40 frames spread along one default trial tracked by the demo
PID) of ``render()`` in ``rgb_array`` mode with a redraw at every call (``render_every=1``), of
the same figure rebuilt from scratch every frame (how the env rendered before it kept its
figure: clear, new axes, plot, layout, draw), and of Gymnasium's Pendulum-v1 (needs pygame:
``pip install "gymnasium[classic-control]"``; its row is left out without it), all in one run.
Then ``RecordVideo`` records one whole default trial in a fresh subprocess: wall time, peak
resident memory of that process (ffmpeg, a child, is not counted), the video's length and
size. Target: a frame ≥ 10× cheaper than the rebuilt figure.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import pneumatic_gym  # noqa: F401
from benchmarks.speed import tracking_commands

FRAMES = 40


def rebuild_frame(fig: Any, traj: dict[str, np.ndarray]) -> np.ndarray:
    """One frame drawn the way the env did before it reused its figure (the baseline)."""
    fig.clear()
    top, bottom = fig.subplots(2, 1, sharex=True)
    t = traj["t"]
    top.plot(t, traj["y_ref"] * 1e3, "k--", lw=1.0, label="reference $y_d$")
    top.plot(t, traj["y_meas"] * 1e3, color="tab:orange", lw=0.6, alpha=0.7, label="measured")
    top.plot(t, traj["y_true"] * 1e3, color="tab:blue", lw=1.0, label="position $x_p$")
    top.legend(loc="upper right", fontsize=8)
    bottom.plot(t, (traj["y_ref"] - traj["y_true"]) * 1e3, color="tab:red", lw=0.8)
    fig.tight_layout()
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def servo_frames() -> dict[str, float]:
    """Median ms per frame: the env's renderer and the rebuilt-figure baseline, same frames."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    actions = tracking_commands(0)
    env = gym.make("PneumaticServo-v0", render_mode="rgb_array", render_every=1)
    env.reset(seed=0)
    fig = Figure(figsize=(6.4, 4.8), dpi=80)
    FigureCanvasAgg(fig)
    at = set(np.linspace(1, len(actions), FRAMES).astype(int).tolist())
    ours, rebuilt = [], []
    env.render()  # the first frame builds the figure
    for k, a in enumerate(actions, start=1):
        env.step(a)
        if k in at:
            t0 = time.perf_counter()
            env.render()
            ours.append(time.perf_counter() - t0)
            traj = env.unwrapped.trajectory()
            t0 = time.perf_counter()
            rebuild_frame(fig, traj)
            rebuilt.append(time.perf_counter() - t0)
    env.close()
    return {"servo_ms": 1e3 * float(np.median(ours)), "rebuilt_ms": 1e3 * float(np.median(rebuilt))}


def pendulum_frame() -> float | None:
    """Median ms per ``rgb_array`` frame of Pendulum-v1 (None without pygame)."""
    try:
        import pygame  # noqa: F401
    except ImportError:
        return None
    env = gym.make("Pendulum-v1", render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    times = []
    for _ in range(FRAMES):
        env.step(env.action_space.sample())
        t0 = time.perf_counter()
        env.render()
        times.append(time.perf_counter() - t0)
    env.close()
    return 1e3 * float(np.median(times))


def video_child() -> dict[str, Any]:
    """Record one default trial (run in a fresh process: its peak memory is the figure)."""
    from moviepy import VideoFileClip

    base_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    actions = tracking_commands(0)
    with tempfile.TemporaryDirectory() as tmp:
        env = gym.make("PneumaticServo-v0", render_mode="rgb_array")
        env = gym.wrappers.RecordVideo(env, tmp, episode_trigger=lambda _: True)
        t0 = time.perf_counter()
        env.reset(seed=0)
        for a in actions:
            env.step(a)
        env.close()
        wall = time.perf_counter() - t0
        (video,) = Path(tmp).glob("*.mp4")
        with VideoFileClip(str(video)) as clip:
            length = float(clip.duration)
        size = video.stat().st_size
    return {
        "wall_s": wall,
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "rss_before_mib": base_kib / 1024,
        "video_length_s": length,
        "video_mib": size / 2**20,
        "trial_s": len(actions) * 1e-3,
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=None, help="write the results JSON here")
    p.add_argument("--video-child", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.video_child:
        print(json.dumps(video_child()))
        return {}
    res: dict[str, Any] = {"machine": platform.platform(), "frames": FRAMES}
    res.update(servo_frames())
    res["pendulum_ms"] = pendulum_frame()
    res["speedup_vs_rebuilt"] = res["rebuilt_ms"] / res["servo_ms"]
    child = subprocess.run(
        [sys.executable, "-m", "benchmarks.render", "--video-child"],
        capture_output=True,
        text=True,
        check=True,
    )
    res["video"] = json.loads(child.stdout.strip().splitlines()[-1])
    res["targets"] = {"frame_ge_10x_cheaper_than_rebuilt": res["speedup_vs_rebuilt"] >= 10.0}
    print_table(res)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(res, indent=2) + "\n")
    return res


def print_table(res: dict[str, Any]) -> None:
    pend = res["pendulum_ms"]
    print("| rgb_array frame                          | ms per frame |")
    print("|------------------------------------------|-------------:|")
    print(f"| PneumaticServo-v0 (figure reused)        | {res['servo_ms']:12.2f} |")
    print(f"| same figure rebuilt every frame (before) | {res['rebuilt_ms']:12.2f} |")
    if pend is not None:
        print(f"| Pendulum-v1                              | {pend:12.2f} |")
    print(f"\nspeed-up vs rebuilt: {res['speedup_vs_rebuilt']:.1f}×")
    v = res["video"]
    print(
        f"RecordVideo of one {v['trial_s']:g} s trial: {v['wall_s']:.1f} s wall, peak RSS "
        f"{v['peak_rss_mib']:.0f} MiB (after imports {v['rss_before_mib']:.0f} MiB), "
        f"video {v['video_length_s']:.2f} s, "
        f"{v['video_mib']:.2f} MiB"
    )


if __name__ == "__main__":
    main()
