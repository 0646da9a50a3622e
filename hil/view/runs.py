"""A finished `tailhook fly` run into a recording: the approach, the trap, and their events
(glide-path capture, threshold, each gear's touchdown, engagement, stop or bolter, envelope
warnings) on the scenario's clock."""

from __future__ import annotations

import math

import numpy as np

from fullorder.arrest import COL, GEAR_NAMES

from .recording import Recording
from .tracks import approach_tracks, cable_segments, trap_tracks


def _touchdowns(log: np.ndarray, t0_s: float) -> list[tuple[float, str, str]]:
    out = []
    for g in GEAR_NAMES:
        on = np.flatnonzero(log[:, COL[f"{g}_tire_N"]] > 0.0)
        if on.size:
            out.append((float(log[on[0], COL["t_s"]] + t0_s), f"touchdown {g.replace('_', ' ')} gear", "INFO"))
    return out


def fly_events(summary: dict, approach, trap, handover) -> list[tuple[float, str, str]]:
    """(t [s], text, level) of a fly run, in time order."""
    ev = []
    if approach is not None:
        t_capture = float(approach.sim.state.events[0])
        if t_capture > 0.0:
            ev.append((t_capture, "glide path captured", "INFO"))
        if summary.get("t_threshold_s") is not None:
            ev.append((summary["t_threshold_s"], f"threshold: hook {summary['hook_to_ramp_m']:.2f} m above the deck, "
                       f"{summary['threshold_x_from_ramp_m']:.1f} m past the ramp", "INFO"))
        elif summary["outcome"] in ("bolter", "timeout", "diverged"):
            ev.append((float(approach.log[-1, 0]), f"approach: {summary['outcome']}", "WARN"))
    if trap is not None:
        t0 = handover.t_s
        ev += _touchdowns(trap.log, t0)
        if summary.get("engaged"):
            ev.append((summary["t_engage_s"], f"engaged wire {summary['wire']} at {summary['engaging_speed_mps']:.1f} m/s",
                       "INFO"))
        if summary.get("t_stop_s") is not None:
            ev.append((summary["t_stop_s"], f"stopped: {summary['stopping_distance_m']:.1f} m, peak hook load "
                       f"{summary['peak_hook_load_kN']:.0f} kN", "INFO"))
        elif "outcome" in summary and summary["outcome"] not in ("stopped", "threshold"):
            ev.append((float(trap.log[-1, COL["t_s"]] + t0), f"trap: {summary['outcome']}", "WARN"))
        for comp, e in (summary.get("envelope") or {}).items():
            if isinstance(e, dict) and e.get("frames_outside"):
                ev.append((t0 + e["first_t_s"], f"envelope: {comp} outside its training range ({e['first_feature']}, "
                           f"{e['frames_outside']} frames)", "WARN"))
    return sorted((e for e in ev if math.isfinite(e[0])), key=lambda e: e[0])


def record_fly(rec: Recording, summary: dict, approach, trap, handover) -> None:
    """Send a fly run's approach and trap tracks and its events into rec."""
    if approach is not None:
        rec.send_tracks(approach_tracks(approach.log, rec.scene))
    if trap is not None:
        rec.send_tracks(trap_tracks(trap.log, handover.t_s, rec.scene, handover.wind, handover.surfaces))
        if trap.lines is not None:  # the ROM backend
            rec.send_cable_lines(trap.log[:, COL["t_s"]] + handover.t_s, trap.lines)
        else:
            rec.send_cables(*cable_segments(trap.snapshots, handover.t_s))
    for t, text, level in fly_events(summary, approach, trap, handover):
        rec.event(t, text, level)
