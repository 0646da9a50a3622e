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


def mil_std_2066_trend() -> tuple[np.ndarray, np.ndarray, str]:
    """(D_N, L_N, source) of the MIL-STD-2066 trend curve shipped as data (an assumed shape, see the file)."""
    import tomllib

    from .config import DATA_DIR

    with open(DATA_DIR / "mil_std_2066_trend.toml", "rb") as fh:
        d = tomllib.load(fh)
    return np.array(d["d_n"]), np.array(d["l_n"]), d["source"]


def nondimensional_load(trap_log: np.ndarray, t0: float, summary: dict) -> tuple[np.ndarray, np.ndarray]:
    """(D_N, L_N) of the trap from engagement: D_N = x / R, L_N = F R / (M v^2) (paper Eqs. 7-8 with
    c = 1); t0: scenario time of the trap log's zero."""
    from fullorder.arrest import COL

    after = trap_log[:, COL["t_s"]] + t0 >= summary["t_engage_s"]
    x = trap_log[after, COL["x_m"]] - trap_log[after, COL["x_m"]][0]
    r = summary["stopping_distance_m"]
    m = summary["mass_kg"]
    v = summary["engaging_speed_mps"]
    return x / r, trap_log[after, COL["hook_load_N"]] * r / (m * v * v)


def trap_figures(trap_log: np.ndarray, t0: float, summary: dict, approach_log: np.ndarray | None,
                 out_dir: Path) -> list[Path]:
    """Figs. 12 (velocity and acceleration), 15 (tire, hook, buffer and cable loads) and 10 (arresting
    load against MIL-STD-2066) equivalents of the full-order trap (t0: scenario time of the handover)."""
    from fullorder.arrest import ACCEL_CUTOFF_HZ, COL, lowpass

    c = lambda k: trap_log[:, COL[k]]  # noqa: E731
    t = c("t_s") + t0
    dt = float(np.median(np.diff(t)))
    ax_f = lowpass(np.gradient(c("vx_mps"), t), dt, ACCEL_CUTOFF_HZ)
    az_f = lowpass(np.gradient(c("vz_mps"), t), dt, ACCEL_CUTOFF_HZ)
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    if approach_log is not None:
        ta = approach_log[:, LOG["t_s"]]
        axs[0, 0].plot(ta, -approach_log[:, LOG["climb_rate_mps"]], lw=1.0, color="0.5", label="approach (RK4)")
        axs[0, 1].plot(ta, -approach_log[:, LOG["range_rate_mps"]], lw=1.0, color="0.5", label="approach (RK4)")
    _panel(axs[0, 0], t, [(c("vz_mps"), "trap (Newmark)")], "vertical velocity, down [m/s]")
    _panel(axs[0, 1], t, [(c("vx_mps"), "trap (Newmark)")], "longitudinal velocity over the deck [m/s]")
    _panel(axs[1, 0], t, [(az_f, f"vertical, {ACCEL_CUTOFF_HZ:g} Hz low-pass")], "acceleration, down [m/s^2]")
    _panel(axs[1, 1], t, [(ax_f, f"longitudinal, {ACCEL_CUTOFF_HZ:g} Hz low-pass")], "acceleration [m/s^2]")
    for ax in axs.flat:
        ax.legend(fontsize=8)
    for ax in axs[1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Velocity and acceleration (paper Fig. 12)")
    paths = [_save(fig, out_dir / "trap_fig12.png")]
    fig, axs = plt.subplots(3, 2, figsize=(11, 10), sharex=True)
    gears = (("main_left", "MLG left"), ("main_right", "MLG right"), ("nose", "NLG"))
    _panel(axs[0, 0], t, [(c(f"{g}_tire_lat_N") / 1e3, n) for g, n in gears], "lateral tire force [kN]")
    _panel(axs[0, 1], t, [(c(f"{g}_tire_N") / 1e3, n) for g, n in gears], "vertical tire force [kN]")
    _panel(axs[1, 0], t, [(c("hook_load_N") / 1e3, "hook load")], "arresting load [kN]")
    _panel(axs[1, 1], t, [(c("hook_fy_N") / 1e3, "lateral")], "hook lateral force [kN]")
    _panel(axs[2, 0], t, [(c(f"{g}_oil_N") / 1e3, n) for g, n in gears], "buffer hydraulic (oil) force [kN]")
    _panel(axs[2, 1], t, [(c("cable_left_N") / 1e3, "3.5 m left of the hook"), (c("cable_right_N") / 1e3, "3.5 m right")],
           "pendant axial force [kN]")
    for ax in axs[2]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Loads of the landing gear, hook and cable (paper Fig. 15)")
    paths.append(_save(fig, out_dir / "trap_fig15.png"))
    if summary.get("engaged") and summary.get("stopping_distance_m"):
        d_n, l_n = nondimensional_load(trap_log, t0, summary)
        ref_d, ref_l, source = mil_std_2066_trend()
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(d_n, l_n, lw=1.0, label="full-order model")
        ax.plot(ref_d, ref_l, "k--", lw=1.5, label="MIL-STD-2066 trend (assumed shape, see data file)")
        ax.set_xlabel("non-dimensional stopping distance D_N = x / R")
        ax.set_ylabel("non-dimensional load L_N = F R / (M v^2)")
        ax.set_xlim(0.0, 1.1)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("Arresting load against MIL-STD-2066 (paper Fig. 10)", fontsize=10)
        ax.text(0.01, 0.01, source, transform=ax.transAxes, fontsize=6, va="bottom")
        paths.append(_save(fig, out_dir / "trap_fig10.png"))
    return paths


DATASET_SCATTER = ("mass_kg", "engaging_speed_mps", "sink_rate_mps", "off_centre_m")


def dataset_figures(out_dir: Path, plots_dir: Path) -> list[Path]:
    """A dataset at a glance: the landings' conditions against each other (done, failed) and every
    landing's hook load and every component run's interface force against time."""
    from rom.dataset import load_manifest, read_run, run_file

    man = load_manifest(out_dir)
    runs = list(man["runs"].values())
    landings = [r for r in runs if r["kind"] == "landing"]
    paths = []
    if landings:
        keys = DATASET_SCATTER
        fig, axs = plt.subplots(len(keys) - 1, len(keys) - 1, figsize=(10, 9), squeeze=False)
        for i in range(1, len(keys)):
            for j in range(len(keys) - 1):
                ax = axs[i - 1, j]
                if j >= i:
                    ax.axis("off")
                    continue
                for status, colour in (("done", "tab:blue"), ("failed", "tab:red"), ("pending", "0.7")):
                    sel = [r for r in landings if r["status"] == status]
                    if sel:
                        ax.scatter([r["conditions"][keys[j]] for r in sel], [r["conditions"][keys[i]] for r in sel],
                                   s=14, c=colour, label=status)
                ax.set_xlim(*man["ranges"]["landing"][keys[j]])
                ax.set_ylim(*man["ranges"]["landing"][keys[i]])
                if i == len(keys) - 1:
                    ax.set_xlabel(keys[j])
                if j == 0:
                    ax.set_ylabel(keys[i])
                ax.grid(alpha=0.3)
        axs[0, 0].legend(fontsize=8)
        fig.suptitle(f"sweep {man['sweep']['name']}: landing conditions")
        paths.append(_save(fig, plots_dir / "dataset_conditions.png"))
    done = [r for r in runs if r["status"] == "done"]
    if done:
        fig, axs = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        for r in done:
            a = read_run(run_file(out_dir, r["run_id"]))["arrays"]
            t = a["t_s"]
            if r["kind"] == "landing":
                axs[0].plot(t, a["diagnostics"][:, a["diagnostics:columns"].index("hook_load_N")] / 1e3, lw=0.8)
            for name in ("interface/nose/wrench", "interface/main_left/wrench", "interface/hook/wrench"):
                if r["kind"] != "landing" and name in a:
                    axs[1].plot(t, -a[name][:, 2] / 1e3, lw=0.8, label=f"{r['run_id']}")
        axs[0].set_ylabel("landings: hook load [kN]")
        axs[1].set_ylabel("component runs: upward force\non the airframe [kN]")
        axs[1].set_xlabel("time from the start of the run [s]")
        for ax in axs:
            ax.grid(alpha=0.3)
        paths.append(_save(fig, plots_dir / "dataset_histories.png"))
    return paths


def validation_figures(case: dict, plots_dir: Path) -> list[Path]:
    """The validation's worst case: the ROM against the full-order model over time (hook load,
    gear tire loads, speed along the deck), hil.validation's case with its logs."""
    from fullorder.arrest import COL

    rom_log, t_fom, diag, cols, state = case["_logs"]
    t_rom = rom_log[:, COL["t_s"]]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    d = {c: diag[:, i] for i, c in enumerate(cols)}
    axes[0].plot(t_fom, d["hook_load_N"] / 1e3, "k", lw=1.2, label="full-order")
    axes[0].plot(t_rom, rom_log[:, COL["hook_load_N"]] / 1e3, "C3", lw=1.0, label="ROM")
    axes[0].set_ylabel("hook load [kN]")
    axes[0].legend(loc="upper right")
    for k, g in enumerate(("nose", "main_left", "main_right")):
        axes[1].plot(t_fom, d[f"{g}_tire_N"] / 1e3, color=f"C{k}", lw=1.2, label=f"{g} full-order")
        axes[1].plot(t_rom, rom_log[:, COL[f"{g}_tire_N"]] / 1e3, color=f"C{k}", lw=1.0, ls="--", label=f"{g} ROM")
    axes[1].set_ylabel("tire load [kN]")
    axes[1].legend(loc="upper right", fontsize=7, ncol=3)
    axes[2].plot(t_fom, state[:, 3], "k", lw=1.2, label="full-order")
    axes[2].plot(t_rom, rom_log[:, COL["vx_mps"]], "C3", lw=1.0, label="ROM")
    axes[2].set_ylabel("speed along the deck [m/s]")
    axes[2].set_xlabel("time after the threshold [s]")
    e = case["errors"]
    fmt = lambda v: "-" if v is None else f"{100 * v:.1f} %"  # noqa: E731
    fig.suptitle(f"worst held-out case {case['run_id']}: hook-load NRMSE {fmt(e['hook_load_nrmse'])}, peak "
                 f"{fmt(e['peak_hook_load_err'])}, stop {fmt(e['stopping_distance_err'])}", fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3)
    return [_save(fig, plots_dir / "validation_worst_case.png")]
