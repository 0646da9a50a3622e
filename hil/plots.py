"""Time-history figures (PNG) like the paper's Figs. 8 (trim), 11 (trajectory) and 13 (attitude)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .scenario.simulation import LOG  # noqa: E402

DEG = 180.0 / np.pi


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)  # atomic: a reader never sees half a file
    return path


def _panel(ax, t, series, ylabel):
    for values, label in series:
        ax.plot(t, values, label=label, lw=1.2)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if len(series) > 1:
        ax.legend(fontsize=8)


def trim_figure(log: np.ndarray, out_dir: Path) -> list[Path]:
    """Fig. 8 equivalent: force, moment, attitude, rates, velocity and controls of the trim case."""
    t = log[:, LOG["t_s"]]
    c = lambda k: log[:, LOG[k]]  # noqa: E731
    fig, axs = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    _panel(axs[0, 0], t, [(c("force_x_N") / 1e3, "Fx"), (c("force_y_N") / 1e3, "Fy"), (c("force_z_N") / 1e3, "Fz")], "aero + thrust force [kN]")
    _panel(axs[0, 1], t, [(c("moment_x_Nm") / 1e3, "L"), (c("moment_y_Nm") / 1e3, "M"), (c("moment_z_Nm") / 1e3, "N")], "moment [kN m]")
    _panel(axs[1, 0], t, [(c("roll_rad") * DEG, "roll"), (c("pitch_rad") * DEG, "pitch"), (c("alpha_rad") * DEG, "alpha"), (c("beta_rad") * DEG, "beta")], "angle [deg]")
    _panel(axs[1, 1], t, [(c("p_rps") * DEG, "p"), (c("q_rps") * DEG, "q"), (c("r_rps") * DEG, "r")], "body rate [deg/s]")
    _panel(axs[2, 0], t, [(c("airspeed_mps"), "airspeed"), (c("climb_rate_mps"), "climb rate")], "velocity [m/s]")
    _panel(axs[2, 1], t, [(c("elevator_rad") * DEG, "elevator"), (c("aileron_rad") * DEG, "aileron"), (c("rudder_rad") * DEG, "rudder"), (c("flap_rad") * DEG, "flap"), (c("throttle") * 10, "throttle x10")], "control [deg]")
    for ax in axs[2]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Trim: from 67 m/s, pitch 5.5 deg, roll 7 deg to level flight (paper Fig. 8)")
    return [_save(fig, out_dir / "trim_fig8.png")]


def approach_figures(log: np.ndarray, beam_tan: float, out_dir: Path) -> list[Path]:
    """Figs. 11 (trajectory relative to the deck) and 13 (attitude, controls) equivalents."""
    t = log[:, LOG["t_s"]]
    c = lambda k: log[:, LOG[k]]  # noqa: E731
    rng = c("range_m")
    fig, axs = plt.subplots(3, 1, figsize=(10, 9))
    axs[0].plot(-rng, c("aim_height_m"), label="hook")
    axs[0].plot(-rng, np.maximum(0.0, np.minimum(rng * beam_tan, c("aim_height_m")[0])), "--", label="glide path")
    axs[0].set_xlabel("distance to the aim point along the landing axis [m]")
    axs[0].set_ylabel("height above the aim point [m]")
    axs[0].set_title("side view (paper Fig. 11b)")
    axs[1].plot(-rng, c("lateral_m"))
    axs[1].set_xlabel("distance to the aim point [m]")
    axs[1].set_ylabel("lateral offset [m]")
    axs[1].set_title("top view (paper Fig. 11c)")
    _panel(axs[2], t, [(c("airspeed_mps"), "airspeed [m/s]"), (-c("climb_rate_mps") * 10, "sink rate x10 [m/s]")], "")
    axs[2].set_xlabel("time [s]")
    for ax in axs[:2]:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8) if ax is axs[0] else None
    paths = [_save(fig, out_dir / "approach_fig11.png")]
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    _panel(axs[0, 0], t, [(c("alpha_rad") * DEG, "alpha"), (c("pitch_rad") * DEG, "pitch")], "angle [deg]")
    _panel(axs[0, 1], t, [(c("beta_rad") * DEG, "sideslip"), (c("yaw_rad") * DEG, "yaw")], "angle [deg]")
    _panel(axs[1, 0], t, [(c("elevator_rad") * DEG, "elevator"), (c("flap_rad") * DEG, "flap"), (c("q_rps") * DEG, "q [deg/s]")], "deg")
    _panel(axs[1, 1], t, [(c("rudder_rad") * DEG, "rudder"), (c("aileron_rad") * DEG, "aileron"), (c("p_rps") * DEG, "p [deg/s]"), (c("r_rps") * DEG, "r [deg/s]")], "deg")
    for ax in axs[1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Approach: attitude and controls (paper Fig. 13)")
    paths.append(_save(fig, out_dir / "approach_fig13.png"))
    return paths
