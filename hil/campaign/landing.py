"""One landing of a campaign: the configuration of its conditions, the approach from the gate with
the built-in law (the campaign's controller variant), then the trap with the ROM ground loads, into
one row of results (RESULTS).

Outcomes (OUTCOMES):
- `trap`: a wire caught and the aircraft stopped;
- `bolter`: no wire caught, the hook touching the deck only past the last wire or not at all (landed
  long or flew over), or the approach passing the landing area above the threshold;
- `hook_skip`: no wire caught though the hook point touched the deck before the last wire (it
  bounced over them);
- `ramp_strike`: the hook point crossed the ramp below the deck's level (ramp clearance < 0);
- `no_threshold`: the approach's time ran out above the threshold; `time_limit`: caught but not
  stopped within the trap's time limit; `diverged`: the state went non-finite;
- `failed`: the landing could not be set up or flown (no trim, a model the builders refuse); the
  row keeps the error.
"""

from __future__ import annotations

import math
import time

import numpy as np

from fullorder.arrest import COL

from ..airframe.model import hook_point_body, with_cg_shift
from ..config import Config
from ..datagen.cases import mass_config
from ..control.interface import OBS_AIM_HEIGHT, OBS_LATERAL, OBS_RANGE
from ..frames import quat_to_dcm
from ..scenario.arrest import handover_from_approach
from ..scenario.build import Gate
from ..scenario.rom_trap import run_trap_rom
from ..scenario.runs import run_approach
from ..training import conditions_outside, handover_conditions

OUTCOMES = ("trap", "bolter", "hook_skip", "ramp_strike", "no_threshold", "time_limit", "diverged", "failed")
HOOK_TOUCH_M = 0.02  # the hook point is on the deck when its height is below this [m]
# Result columns: name -> unit or meaning (nan where the landing has no such value).
RESULTS = {
    "outcome": "OUTCOMES index", "wire": "wire caught (1-based; 0: none)",
    "ramp_clearance_m": "hook point above the deck at the ramp (the ramp strike margin)",
    "threshold_glide_slope_error_m": "hook above the beam at the engagement threshold",
    "threshold_lineup_error_m": "hook to starboard of the centreline at the threshold",
    "touchdown_sink_rate_mps": "sink rate relative to the deck at the first main-gear contact",
    "touchdown_off_centre_m": "hook point off the centreline at the first main-gear contact",
    "engaging_speed_mps": "speed relative to the deck at engagement",
    "peak_hook_load_kN": "raw peak", "peak_hook_load_10hz_kN": "10 Hz low-passed peak",
    "stopping_distance_m": "CG travel from engagement to stop",
    "peak_decel_mps2": "10 Hz low-passed", "peak_nlg_kN": "nose tire, vertical",
    "peak_mlg_left_kN": "left main tire, vertical", "peak_mlg_right_kN": "right main tire, vertical",
    "max_hook_stress_MPa": "von Mises, raw", "max_hook_stress_10hz_MPa": "von Mises, 10 Hz low-passed",
    "envelope_frames_outside": "ROM frames outside the training envelope (the monitor fired: > 0)",
    "conditions_outside": "threshold conditions outside the ROM's training ranges (count)",
    "sim_s": "simulated seconds, gate to end", "wall_s": "wall seconds of this landing",
}


def landing_setup(cfg: Config, cond: dict, controllers: dict, gate_range_m: float) -> tuple[Config, Gate]:
    """The configuration and the gate of a landing with conditions cond (spec.Campaign.landing);
    conditions absent from cond keep the configuration's values."""
    if "mass_kg" in cond:
        cfg = mass_config(cfg, cond["mass_kg"])
    mass = cfg.aircraft["mass"]["mass_kg"]
    if "weight_setting_error_kg" in cond:
        cfg = cfg.with_value("arresting_gear", "engine.weight_setting_kg", mass + cond["weight_setting_error_kg"])
    if cond.get("cg_shift_m", 0.0) != 0.0:
        cfg = with_cg_shift(cfg, (cond["cg_shift_m"], 0.0, 0.0))
    for key, env_key in (("wod_speed_mps", "speed_mps"), ("wod_angle_deg", "angle_deg")):
        if key in cond:
            cfg = cfg.with_value("environment", f"wind_over_deck.{env_key}", cond[key])
    for key, value in controllers[cond["controller"]].items():
        cfg = cfg.with_value("control", key, value)
    cfg = cfg.with_value("environment", "seed", int(cond["environment_seed"]))
    gate = Gate(gate_range_m, cond.get("glide_slope_error_m", 0.0), cond.get("lineup_error_m", 0.0),
                cfg.scenario["approach"]["airspeed_mps"] + cond.get("airspeed_error_mps", 0.0))
    return cfg, gate


def _attitude(row: np.ndarray) -> np.ndarray:
    """Body -> landing-area frame of a trap log row."""
    r = np.zeros((3, 3))
    quat_to_dcm(np.ascontiguousarray(row[COL["quat_w"]:COL["quat_w"] + 4]), 0, r)
    return r


def _touchdown(log: np.ndarray, hook_b: np.ndarray) -> tuple[float, float]:
    """(sink rate [m/s], hook point off the centreline [m]) at the first main-gear contact of the
    trap's log; nan if the mains never touch."""
    contact = np.flatnonzero((log[:, COL["main_left_tire_N"]] > 0.0) | (log[:, COL["main_right_tire_N"]] > 0.0))
    if contact.size == 0:
        return math.nan, math.nan
    row = log[contact[0]]
    r = _attitude(row)
    return float(row[COL["vz_mps"]]), float(row[COL["y_m"]] + (r @ hook_b)[1])


def _skipped(log: np.ndarray, hook_b: np.ndarray, last_wire_m: float) -> bool:
    """Whether the hook point touched the deck before the last wire (x from the ramp)."""
    for row in log[log[:, COL["point_height_m"]] < HOOK_TOUCH_M]:
        r = _attitude(row)
        return bool(row[COL["x_m"]] + (r @ hook_b)[0] < last_wire_m)
    return False


def _empty(sim_s: float) -> dict:
    out = {k: math.nan for k in RESULTS}
    out.update(wire=0, envelope_frames_outside=0, conditions_outside=0, sim_s=sim_s, error=None)
    return out


def fly_landing(cfg: Config, rom, cond: dict, controllers: dict, gate_range_m: float) -> dict:
    """One landing, gate to stop (or bolter), with the ROM `rom` (hil.roms.LoadedRom): its RESULTS
    and `error` (None, or why the landing failed)."""
    t0 = time.perf_counter()
    try:
        out = _fly(cfg, rom, cond, controllers, gate_range_m)
    except Exception as exc:  # no trim, a model the builders refuse, a defect: kept in the table, the campaign goes on
        out = _empty(0.0)
        out.update(outcome=OUTCOMES.index("failed"), error=f"{type(exc).__name__}: {exc}")
    out["wall_s"] = time.perf_counter() - t0
    return out


def _fly(cfg: Config, rom, cond: dict, controllers: dict, gate_range_m: float) -> dict:
    cfg, gate = landing_setup(cfg, cond, controllers, gate_range_m)
    approach = run_approach(cfg, gate)
    a = approach.summary
    out = _empty(a["sim_s"])
    if a["ramp_clearance_m"] is not None:
        out["ramp_clearance_m"] = a["ramp_clearance_m"]
    if not a["reached_threshold"]:
        out["outcome"] = OUTCOMES.index({"bolter": "bolter", "diverged": "diverged"}.get(a["outcome"], "no_threshold"))
        return out
    sim = approach.sim
    obs = sim.state.obs
    out["threshold_glide_slope_error_m"] = float(obs[OBS_AIM_HEIGHT] - obs[OBS_RANGE] * sim.model.beam_tan)
    out["threshold_lineup_error_m"] = float(obs[OBS_LATERAL])
    handover = handover_from_approach(cfg, sim)
    trap = run_trap_rom(cfg, handover, rom.model)
    s, log = trap.summary, trap.log
    hook_b = hook_point_body(cfg.aircraft["hook"])
    wires = cfg.carrier["wires"]["distance_from_ramp_m"][:cfg.arresting_gear["wires"]["count"]]
    if a["ramp_clearance_m"] is not None and a["ramp_clearance_m"] < 0.0:
        outcome = "ramp_strike"
    elif s["outcome"] == "stopped":
        outcome = "trap"
    elif s["outcome"] == "bolter":
        outcome = "hook_skip" if _skipped(log, hook_b, wires[-1]) else "bolter"
    else:
        outcome = s["outcome"].replace(" ", "_")
    out["outcome"] = OUTCOMES.index(outcome)
    out["wire"] = s["wire"] or 0
    out["touchdown_sink_rate_mps"], out["touchdown_off_centre_m"] = _touchdown(log, hook_b)
    for k in ("engaging_speed_mps", "peak_hook_load_kN", "peak_hook_load_10hz_kN", "stopping_distance_m",
              "peak_decel_mps2", "peak_nlg_kN", "peak_mlg_left_kN", "peak_mlg_right_kN", "max_hook_stress_MPa",
              "max_hook_stress_10hz_MPa"):
        if s[k] is not None and (s["engaged"] or k.startswith(("peak_nlg", "peak_mlg"))):
            out[k] = float(s[k])
    out["envelope_frames_outside"] = int(s["envelope"]["frames_outside_total"])
    out["conditions_outside"] = len(conditions_outside(rom.artifact.meta, handover_conditions(cfg, handover)))
    out["sim_s"] = a["sim_s"] + s["frames"] * s["frame_s"]
    return out
