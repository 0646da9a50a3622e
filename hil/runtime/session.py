"""`tailhook hil` and `tailhook bench hil`: the link asked for, the ground backend, the loop."""

from __future__ import annotations

import statistics
from pathlib import Path

import numpy as np

from ..airframe.model import build_airframe
from ..config import Config, ConfigError
from .exposure import check_exposure
from .loop import HilOptions, run_hil
from .scheduler import empty_loop

LINKS = ("zenoh", "px4", "ardupilot", "pilot", "builtin")
EMPTY_LOOP_S = 10.0


def command_limits(cfg: Config) -> tuple[np.ndarray, np.ndarray]:
    """The commands' allowed ranges (elevator, aileron, rudder, flap [rad], throttle): links reject
    anything outside."""
    af = build_airframe(cfg)
    return np.append(af.surface_lo, af.throttle_lo), np.append(af.surface_hi, af.throttle_hi)


def open_link(kind: str, cfg: Config, settings: dict, base_dir: Path | None = None, say=print, view=None):
    lo, hi = command_limits(cfg)
    if kind == "pilot":
        from ..pilot.link import PilotLink

        return PilotLink(settings, float(hi[4]), say=say, view=view)
    if kind == "builtin":
        from ..links.builtin_link import BuiltinLink

        return BuiltinLink(settings)
    if kind == "zenoh":
        from ..links.zenoh_link import ZenohLink

        return ZenohLink(settings, lo, hi, base_dir)
    if kind == "px4":
        from ..links.px4_link import Px4Link

        return Px4Link(settings, lo, hi)
    if kind == "ardupilot":
        from ..links.ardupilot_link import ArduPilotLink

        return ArduPilotLink(settings, lo, hi)
    raise ConfigError(f"--link {kind!r}: expected one of {', '.join(LINKS)}")


def run_session(cfg: Config, settings: dict, link_kind: str, backend: str, rom_path: str | None, opts: HilOptions,
                say=print, base_dir: Path | None = None, view_opts=None, grpc_url: str | None = None,
                expose: bool = False) -> dict:
    """view_opts: hil.view.recording.ViewOptions (the run recorded live), with a started viewer's
    grpc_url for --view and --web; expose: allow the link to listen beyond this machine
    (hil/runtime/exposure.py)."""
    check_exposure(settings, link_kind, expose, say)
    rom = None
    if backend == "rom":
        from ..roms import load_rom

        rom = load_rom(rom_path, cfg)
    elif backend != "none":
        raise ConfigError(f"--backend {backend!r}: the HIL loop runs with rom (real time) or none (the run ends at "
                          "the engagement threshold); the full-order model is not real time")
    view = None
    if view_opts is not None and view_opts.enabled:
        from ..view.live import LiveView
        from ..view.scene import Scene

        view = LiveView(view_opts, Scene.from_config(cfg), cfg.scenario["approach"]["dt_s"], grpc_url,
                        ground_rom=None if rom is None else rom.model)
    link = open_link(link_kind, cfg, settings, base_dir, say=say, view=view)
    view_error = None
    try:
        out = run_hil(cfg, settings, link, rom, opts, say=say, view=view)
    finally:
        link.close()
        if view is not None:
            from ..view.recording import ViewError

            try:
                view.close()
            except ViewError as exc:  # the run's summary still stands: the error goes into it
                view_error = str(exc)
    if view_error is not None:
        out["view"]["error"] = view_error
    if link_kind == "pilot":
        out["debrief"] = link.debriefs
    return out


def _reference_fc(link: str, settings_path: str | None, max_s: float = 900.0) -> "subprocess.Popen":
    import subprocess
    import sys

    tool = Path(__file__).resolve().parents[2] / "tools" / "reference_fc.py"
    cmd = [sys.executable, str(tool), "--link", link, "--max-s", str(max_s)]
    if settings_path:
        cmd += ["--hil-file", str(settings_path)]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def bench_view(cfg: Config, settings: dict, seconds: float, rrd_dir: Path, repeats: int = 2, rom_path: str | None = None,
               settings_path: str | None = None, say=print) -> dict:
    """The loop's per-frame compute without and with the live view recording to an .rrd file (every
    frame's scalars, the 3D scene at its rate), alternated `repeats` times, at 1 kHz for `seconds` of
    simulation with the ROM backend, in two setups: against the external reference controller over
    Zenoh, and with the built-in law in the loop's process (no other process or link: the steadier
    figure). Each overhead: the median over the repeats of the
    runs' mean (and median) compute, with over without. Also the staging call's own cost, timed alone."""
    from ..view.recording import ViewOptions

    setups = {"external": ("zenoh", HilOptions(duration_s=seconds, quiet=True, repeat=True)),
              "builtin": ("builtin", HilOptions(duration_s=seconds, quiet=True, repeat=True))}
    runs = {name: {"without": [], "with": []} for name in setups}
    for r in range(repeats):
        for name, (link, opts) in setups.items():
            for mode in ("without", "with"):
                view = ViewOptions(rrd=str(rrd_dir / f"bench_view_{name}_{r}.rrd")) if mode == "with" else None
                fc = _reference_fc("zenoh", settings_path) if link == "zenoh" else None
                try:
                    res = run_session(cfg, settings, link, "rom", rom_path, opts, say=say, view_opts=view)
                finally:
                    if fc is not None:
                        fc.terminate()
                        fc.wait(10)
                t = res["timing"]
                runs[name][mode].append({k: t[k] for k in ("frames", "compute_us_mean", "compute_us_p50", "compute_us_p99",
                                                            "overruns")})
                say(f"bench view: {name} controller, {mode} the view, run {r + 1}/{repeats}: compute mean "
                    f"{t['compute_us_mean']:.1f} us, p50 {t['compute_us_p50']:.1f} us")
    out = {"benchmark": "view", "seconds": seconds, "repeats": repeats, "runs": runs}
    for name, rr in runs.items():
        med = lambda mode, k: statistics.median(x[k] for x in rr[mode])  # noqa: E731
        out[name] = {"compute_us_mean_without": med("without", "compute_us_mean"),
                     "compute_us_mean_with": med("with", "compute_us_mean"),
                     "overhead_mean": med("with", "compute_us_mean") / med("without", "compute_us_mean") - 1.0,
                     "overhead_p50": med("with", "compute_us_p50") / med("without", "compute_us_p50") - 1.0}
    out["stage_us"] = _stage_cost_us(cfg, rrd_dir)
    return out


def _stage_cost_us(cfg: Config, rrd_dir: Path, frames: int = 20000) -> dict:
    """The loop's side of the view alone: LiveView.stage on an airborne plant, frames times (median
    of 5 rounds, per call)."""
    import time

    from ..view.live import LiveView
    from ..view.recording import ViewOptions
    from ..view.scene import Scene
    from .plant import HilPlant

    plant = HilPlant(cfg)
    cmd = plant.trim_cmd.copy()
    view = LiveView(ViewOptions(rrd=str(rrd_dir / "stage.rrd")), Scene.from_config(cfg), plant.dt)
    try:
        rounds = []
        for _ in range(5):
            t0 = time.perf_counter_ns()
            for _ in range(frames):
                view.stage(plant, cmd)
            rounds.append((time.perf_counter_ns() - t0) / frames / 1e3)
    finally:
        view.close()
    return {"median": statistics.median(rounds), "min": min(rounds)}


def bench_hil(cfg: Config, settings: dict, seconds: float, rom_path: str | None = None,
              settings_path: str | None = None, say=print) -> dict:
    """The loop at its rate for `seconds` with the ROM backend, the Zenoh link and the external
    reference controller (a separate process) flying the scenario again and again; then one
    lockstep run of the scenario with the same controller, for its real-time factor. Beside them,
    the platform's floor: the pacer with empty frames for EMPTY_LOOP_S, sleeping until 200 us
    before each deadline and with the configured wait."""
    out = {"benchmark": "hil", "seconds": seconds}
    period = cfg.scenario["approach"]["dt_s"]
    out["empty_loop"] = [empty_loop(period, spin, EMPTY_LOOP_S) for spin in (200.0, settings["scheduler"]["spin_us"])]
    for lockstep in (False, True):
        fc = _reference_fc("zenoh", settings_path)
        try:
            opts = HilOptions(lockstep=lockstep, duration_s=None if lockstep else seconds, quiet=True,
                              repeat=not lockstep)
            res = run_session(cfg, settings, "zenoh", "rom", rom_path, opts, say=say)
        finally:
            fc.terminate()
            fc.wait(10)
        if lockstep:
            out.update(lockstep_realtime_factor=res["realtime_factor"], lockstep_outcome=res["outcome"],
                       lockstep_sim_s=res["sim_s"])
        else:
            t = res["timing"]
            out.update({k: t[k] for k in ("lateness_us_p50", "lateness_us_p99", "lateness_us_max", "compute_us_p50",
                                          "compute_us_p99", "overrun_fraction", "drift_ms")},
                       frames=t["frames"], overruns=t["overruns"], runs=res["runs"],
                       stale_episodes=res["stale_controls"]["episodes"], controls=res["link_counters"]["controls"])
    return out
