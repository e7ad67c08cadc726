"""The README's figures agree with the committed results they come from."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def render_figures() -> dict[str, str]:
    """The render and video figures as the README prints them, from the committed run of
    ``python -m benchmarks.render --out benchmarks/figures/render/render.json``."""
    res = json.loads((ROOT / "benchmarks/figures/render/render.json").read_text())
    v = res["video"]
    return {
        "render_ms": f"{res['servo_ms']:.1f}",
        "rebuilt_ms": f"{res['rebuilt_ms']:.0f}",
        "pendulum_ms": f"{res['pendulum_ms']:.1f}",
        "video_s": f"{v['wall_s']:.0f}",
        "video_mib": f"{v['peak_rss_mib']:.0f}",
        "video_len": f"{v['video_length_s']:.0f}",
        "video_base_mib": f"{v['rss_before_mib']:.0f}",
    }


def test_readme_render_figures_match_the_committed_run() -> None:
    f = render_figures()
    sentence = (
        f"({f['render_ms']} ms per frame against {f['rebuilt_ms']} ms for a figure rebuilt each "
        f"frame, and\n  {f['pendulum_ms']} ms for Pendulum-v1, in one run of"
    )
    assert sentence in README
    video = (
        f"one\n  default trial took {f['video_s']} s and peaked at {f['video_mib']} MiB "
        f"resident ({f['video_base_mib']} MiB before recording), for a {f['video_len']} s\n  video."
    )
    assert video in README
