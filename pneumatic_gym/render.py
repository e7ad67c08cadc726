"""Rendering of a trial with matplotlib: reference vs position (top) and the error (bottom)."""

from __future__ import annotations

from typing import Any

import numpy as np


def draw_trial(
    fig: Any, traj: dict[str, np.ndarray], *, human: bool
) -> tuple[Any, np.ndarray | None]:
    """Draw ``traj`` (see ``PneumaticServoEnv.trajectory``) into ``fig`` (created when None).

    Returns the figure and, unless ``human``, the RGB image as uint8[H, W, 3]. ``human`` draws
    into a pyplot window and returns no image.
    """
    if fig is None:
        if human:
            import matplotlib.pyplot as plt

            fig = plt.figure(figsize=(6.4, 4.8))
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            fig = Figure(figsize=(6.4, 4.8), dpi=80)
            FigureCanvasAgg(fig)
    fig.clear()
    top, bottom = fig.subplots(2, 1, sharex=True)
    t = traj["t"]
    top.plot(t, traj["y_ref"] * 1e3, "k--", lw=1.0, label="reference $y_d$")
    top.plot(t, traj["y_meas"] * 1e3, color="tab:orange", lw=0.6, alpha=0.7, label="measured")
    top.plot(t, traj["y_true"] * 1e3, color="tab:blue", lw=1.0, label="position $x_p$")
    top.set_ylabel("position [mm]")
    top.legend(loc="upper right", fontsize=8)
    bottom.plot(t, (traj["y_ref"] - traj["y_true"]) * 1e3, color="tab:red", lw=0.8)
    bottom.set_ylabel("error $y_d - x_p$ [mm]")
    bottom.set_xlabel("time [s]")
    fig.tight_layout()
    if human:
        import matplotlib.pyplot as plt

        fig.canvas.draw_idle()
        plt.pause(0.001)
        return fig, None
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    return fig, image


def close_figure(fig: Any) -> None:
    """Close a figure made by :func:`draw_trial`."""
    import matplotlib.pyplot as plt

    plt.close(fig)
