"""The paper's cases as runs with summaries: the trim case and the approach to the engagement threshold."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..config import Config
from ..control.interface import OBS_HOOK_HEIGHT
from .build import Gate, Sim, build_approach, build_trim_case
from .phases import PHASE_BOLTER, PHASE_THRESHOLD
from .simulation import LOG, N_LOG, run_batch


@dataclass(frozen=True)
class RunResult:
    summary: dict       # the JSON summary
    log: np.ndarray     # (rows, N_LOG) time history, columns LOG_CHANNELS
    beam_tan: float     # glide-path slope (deck frame), for plots
    sim: Sim | None = None  # the simulation as it ended (the handover state at the threshold)


def _fly(sim: Sim, duration_s: float) -> tuple[np.ndarray, float, int, bool]:
    n = int(round(duration_s / sim.model.dt))
    log = np.zeros((n // sim.model.log_stride + 2, N_LOG))
    run_batch(sim.model, sim.state, sim.law, sim.law_state, 0, log)  # compile (or load) before timing
    t0 = time.perf_counter()
    steps, rows, finite = run_batch(sim.model, sim.state, sim.law, sim.law_state, n, log)
    return log[:rows], time.perf_counter() - t0, steps, finite


def run_trim(cfg: Config) -> RunResult:
    """Trim case (paper 3.2.1): converged when |roll| and |p|, |q|, |r| stay inside the settle limits
    to the end of the run."""
    sc = cfg.scenario["trim"]
    sim = build_trim_case(cfg)
    log, wall, steps, finite = _fly(sim, sc["duration_s"])
    t = log[:, LOG["t_s"]]
    roll = np.degrees(np.abs(log[:, LOG["roll_rad"]]))
    rates = np.degrees(np.abs(log[:, [LOG["p_rps"], LOG["q_rps"], LOG["r_rps"]]])).max(axis=1)
    outside = (roll >= sc["settle_roll_deg"]) | (rates >= sc["settle_rate_dps"])
    last_out = np.flatnonzero(outside)
    settled_from = 0 if last_out.size == 0 else last_out[-1] + 1
    converged = bool(finite and settled_from < len(t) - 1)
    f = log[-1]
    summary = {
        "converged": converged,
        "t_converge_s": float(t[settled_from]) if converged else None,
        "final": {
            "airspeed_mps": float(f[LOG["airspeed_mps"]]),
            "roll_deg": math.degrees(f[LOG["roll_rad"]]),
            "pitch_deg": math.degrees(f[LOG["pitch_rad"]]),
            "p_dps": math.degrees(f[LOG["p_rps"]]),
            "q_dps": math.degrees(f[LOG["q_rps"]]),
            "r_dps": math.degrees(f[LOG["r_rps"]]),
            "climb_rate_mps": float(f[LOG["climb_rate_mps"]]),
        },
        "wall_s": wall,
        "sim_s": steps * sim.model.dt,
    }
    return RunResult(summary, log, 0.0)


def run_approach(cfg: Config, gate: Gate | None = None) -> RunResult:
    """The default scenario up to the engagement threshold (the airborne phases); from the gate if
    one is given."""
    sc = cfg.scenario["approach"]
    sim = build_approach(cfg, gate)
    log, wall, steps, finite = _fly(sim, sc["duration_s"])
    t = log[:, LOG["t_s"]]
    t_capture, ramp_clearance, x_threshold = sim.state.events[:3]
    phase = int(sim.state.phase[0])
    outcome = ("diverged" if not finite else "threshold" if phase == PHASE_THRESHOLD
               else "bolter" if phase == PHASE_BOLTER else "timeout")
    reached = outcome == "threshold"
    # Stabilised descent: from `stabilised_after_s` after glide-path capture to the surface lock.
    lock = cfg.control["guidance"]["surface_lock_hook_height_m"]
    window = (t >= t_capture + sc["stabilised_after_s"]) & (log[:, LOG["hook_height_m"]] > lock)
    if not window.any():
        window = t >= t_capture
    mean = lambda ch: float(np.mean(log[window, LOG[ch]]))  # noqa: E731
    summary = {
        "approach": {
            "airspeed_mps": mean("airspeed_mps"),
            "sink_rate_mps": -mean("climb_rate_mps"),
            "glide_deg": -math.degrees(mean("gamma_air_rad")),
            "aoa_deg": math.degrees(mean("alpha_rad")),
            "pitch_deg": math.degrees(mean("pitch_rad")),
        },
        "outcome": outcome,
        "reached_threshold": reached,
        "t_threshold_s": float(sim.state.t[0]) if reached else None,
        "hook_to_ramp_m": float(sim.state.obs[OBS_HOOK_HEIGHT]) if reached else None,
        "ramp_clearance_m": None if math.isnan(ramp_clearance) else float(ramp_clearance),
        "threshold_x_from_ramp_m": float(x_threshold) if reached else None,
        "threshold_lateral_m": float(sim.state.hook_deck[1]) if reached else None,
        "deck_glide_slope_deg": math.degrees(math.atan(sim.model.beam_tan)),
        "wall_s": wall,
        "sim_s": steps * sim.model.dt,
    }
    return RunResult(summary, log, sim.model.beam_tan, sim)


def trap_summary(trap: dict, t0: float) -> dict:
    """The full-order trap's summary on the scenario's clock (the trap started at t0)."""
    out = dict(trap)
    for key in ("t_engage_s", "t_stop_s"):
        if out[key] is not None:
            out[key] += t0
    return out


def run_arrest(cfg: Config, scenario: str = "default", partitioned: bool = False, progress=None, rom=None,
               snapshot_interval_s: float | None = None):
    """The trap with the full-order backend, or with the ROM backend rom (hil.roms.LoadedRom): after
    the approach (scenario "default") or from the threshold with scenario [arrest]'s engaging
    conditions ("arrest"). Returns (summary, approach RunResult or None, ArrestResult, handover).
    snapshot_interval_s: the full-order trap keeps full-state snapshots at this interval."""
    from .arrest import handover_at_threshold, handover_from_approach, run_trap
    from .rom_trap import run_trap_rom

    approach = None
    if scenario == "arrest":
        handover = handover_at_threshold(cfg)
    else:
        approach = run_approach(cfg)
        if not approach.summary["reached_threshold"]:
            return dict(approach.summary, engaged=False), approach, None, None
        handover = handover_from_approach(cfg, approach.sim)
    if rom is None:
        trap = run_trap(cfg, handover, partitioned=partitioned, progress=progress,
                        snapshot_interval_s=snapshot_interval_s)
    else:
        from ..training import conditions_outside, handover_conditions

        trap = run_trap_rom(cfg, handover, rom.model, progress=progress)
        trap.summary["rom"] = {**rom.describe(), "conditions_outside": conditions_outside(
            rom.artifact.meta, handover_conditions(cfg, handover))}
        partitioned = True
    summary = trap_summary(trap.summary, handover.t_s)
    if approach is not None:
        # wall_s: the full-order arrest from engagement to stop; the approach's is approach_wall_s.
        summary = {**approach.summary, **summary, "approach_wall_s": approach.summary["wall_s"]}
    summary["coupling"] = "partitioned" if partitioned else "monolithic"
    summary["backend"] = "fullorder" if rom is None else "rom"
    return summary, approach, trap, handover
