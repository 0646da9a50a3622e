"""One run of a sweep: a coupled landing (the full-order trap from the threshold with the case's
engaging conditions, monolithic, the flight model's aero and thrust) or a component run (one gear,
the hook, or the hook with the arresting gear, on a prescribed randomised airframe path), returned
as the arrays and attributes a dataset run holds (rom/dataset.py).

Landing conditions (keys of LANDING_KEYS) and how they enter:
- `mass_kg`: aircraft mass; the inertias scale with it (same radii of gyration), and the approach
  airspeed (the trim the controls and thrust at the handover come from) with its square root;
- `engaging_speed_mps`, `sink_rate_mps`, `pitch_deg`, `roll_deg`, `yaw_deg` (relative to the deck),
  `off_centre_m` (hook off the centreline): scenario [arrest];
- `wire` (1-based): the start is placed so that the hook point reaches the deck `touchdown_lead_m`
  (a sweep setting) before that wire;
- `weight_setting_error_kg`: engine weight setting minus the aircraft mass;
- `deck_seed`: the deck's state at the trap start, drawn from the stationary deck motion: its heave
  and pitch rates change the sink rate relative to the deck, its roll and pitch the attitude relative
  to it (the deck then stays frozen over the trap, as in every trap run).
"""

from __future__ import annotations

import math
import time

import numpy as np

from fullorder.arrest import CHANNELS, COL, GEAR_NAMES, ArrestRun

from ..config import Config, ConfigError
from ..environment.deck_motion import build_deck_motion, stationary_start
from ..scenario.arrest import FlightModelLoads, arrest_setup, handover_at_threshold
from ..airframe.model import build_airframe, hook_point_body
from .paths import PrescribedPath, ThroatForce

LANDING_KEYS = ("mass_kg", "engaging_speed_mps", "off_centre_m", "sink_rate_mps", "roll_deg", "yaw_deg",
                "pitch_deg", "wire", "weight_setting_error_kg", "deck_seed")
INTEGER_KEYS = ("wire", "deck_seed", "path_seed")
COMPONENT_PARTS = {"nose_gear": ("nose",), "main_gear": ("main_left",), "hook": ("hook",),
                   "arresting_gear": ("hook", "wire")}
KINDS = ("landing", *COMPONENT_PARTS)

AIRFRAME_COLUMNS = ("x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "quat_w", "quat_x", "quat_y", "quat_z",
                    "p_rps", "q_rps", "r_rps")
THROAT_COLUMNS = ("throat_x_m", "throat_y_m", "throat_z_m", "throat_vx_mps", "throat_vy_mps", "throat_vz_mps")
WRENCH = ("fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm")
DIAGNOSTICS = ("hook_load_N", "cable_left_N", "cable_right_N", "purchase_left_N", "purchase_right_N", "payout_m",
               "hook_stress_Pa", "hook_pitch_rad", "hook_yaw_rad", "point_height_m", "wire", "engaged",
               *(c for c in CHANNELS if c.startswith(GEAR_NAMES) and "_on_airframe_" not in c))
DECK_FILTER_DT_S = 0.01  # the deck filters' discretisation for their stationary distribution
ENERGY = ("energy_kinetic_J", "energy_stored_J", "energy_dissipated_J", "energy_external_J")


def _scaled_mass(cfg: Config, mass_kg: float) -> Config:
    m0 = cfg.aircraft["mass"]["mass_kg"]
    for key in ("ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2", "ixz_kg_m2"):
        cfg = cfg.with_value("aircraft", f"mass.{key}", cfg.aircraft["mass"][key] * mass_kg / m0)
    return cfg.with_value("aircraft", "mass.mass_kg", mass_kg)


def _deck_state(cfg: Config, seed: int) -> tuple[float, float, float]:
    """(deck downward velocity at the landing area [m/s], deck roll, deck pitch [rad]) drawn from the
    stationary deck motion with this seed."""
    dm = build_deck_motion(cfg.environment, DECK_FILTER_DT_S)
    if not dm.enabled:
        return 0.0, 0.0, 0.0
    x = stationary_start(dm, np.random.default_rng(seed).standard_normal((6, 2)))
    disp, rate = dm.gain * x[:, 0], dm.gain * x[:, 1]
    deck = cfg.carrier["deck"]
    arm_x = deck["ramp_x_m"]  # the landing area is near the ramp, aft of the ship's centre of mass
    arm_y = deck["ramp_y_m"]
    w_down = rate[2] - rate[4] * arm_x + rate[3] * arm_y
    return float(w_down), float(disp[3]), float(disp[4])


def mass_config(cfg: Config, mass_kg: float) -> Config:
    """cfg with the aircraft's mass mass_kg: the inertias scale with it (same radii of gyration) and,
    the approach's angle of attack kept, the approach airspeed (its trim) with its square root."""
    ratio = mass_kg / cfg.aircraft["mass"]["mass_kg"]
    cfg = cfg.with_value("scenario", "approach.airspeed_mps", cfg.scenario["approach"]["airspeed_mps"] * math.sqrt(ratio))
    return _scaled_mass(cfg, mass_kg)


def landing_config(cfg: Config, cond: dict, touchdown_lead_m: float) -> Config:
    """The configuration of a landing case: cfg with the case's conditions applied."""
    cfg = mass_config(cfg, cond["mass_kg"])
    cfg = cfg.with_value("arresting_gear", "engine.weight_setting_kg", cond["mass_kg"] + cond["weight_setting_error_kg"])
    w_deck, roll_deck, pitch_deck = _deck_state(cfg, int(cond["deck_seed"]))
    sink = cond["sink_rate_mps"] - w_deck
    a = cfg.scenario["arrest"]
    wires = cfg.carrier["wires"]["distance_from_ramp_m"]
    k = int(cond["wire"]) - 1
    x_start = wires[k] - touchdown_lead_m - cond["engaging_speed_mps"] * a["hook_height_m"] / max(sink, 0.5)
    values = {"engaging_speed_mps": cond["engaging_speed_mps"], "sink_rate_mps": max(sink, 0.5),
              "pitch_deg": cond["pitch_deg"] - math.degrees(pitch_deck), "roll_deg": cond["roll_deg"] - math.degrees(roll_deck),
              "yaw_deg": cond["yaw_deg"], "lateral_offset_m": cond["off_centre_m"], "x_from_ramp_m": x_start}
    for key, value in values.items():
        cfg = cfg.with_value("scenario", f"arrest.{key}", float(value))
    return cfg


def landing_run(cfg: Config, cond: dict, settings: dict, on_log=None) -> tuple[Config, ArrestRun]:
    """A landing case's configuration and its full-order run, not yet run (settings: a sweep's;
    on_log: ArrestRun's probe)."""
    cfg = landing_config(cfg, cond, settings["touchdown_lead_m"])
    handover = handover_at_threshold(cfg)
    flight = FlightModelLoads(build_airframe(cfg), handover, cfg.scenario["arrest"]["throttle"])
    run = ArrestRun(arrest_setup(cfg), handover.pose, loads=flight,
                    landing_length_m=cfg.carrier["deck"]["landing_area_length_m"],
                    snapshot_interval_s=settings["snapshot_interval_s"], on_log=on_log)
    return cfg, run


def _run_component(cfg: Config, kind: str, cond: dict, settings: dict):
    parts = COMPONENT_PARTS[kind]
    gear = cfg.aircraft["gear"]
    contact = {"nose_gear": gear["nose_m"], "main_gear": gear["main_left_m"]}.get(kind)
    if contact is None:
        contact = hook_point_body(cfg.aircraft["hook"])
    wires = cfg.carrier["wires"]["distance_from_ramp_m"]
    k = int(cond.get("wire", 1)) - 1
    x0 = wires[k] - settings["touchdown_lead_m"] - cond["speed_mps"] * cond["clearance_m"] / cond["sink_rate_mps"]
    path = PrescribedPath(cond, contact, x0)
    throat = ThroatForce(cond) if kind == "hook" else None
    run = ArrestRun(arrest_setup(cfg), path.start(), airframe=path, parts=parts, throat_force=throat,
                    landing_length_m=cfg.carrier["deck"]["landing_area_length_m"],
                    snapshot_interval_s=settings["snapshot_interval_s"])
    return cfg, run


def check_cases(cfg: Config, cases) -> None:
    """Refuse, before anything runs, cases the configuration cannot hold (a wire it does not have)."""
    count = cfg.arresting_gear["wires"]["count"]
    for case in cases:
        wire = case["conditions"].get("wire", 1)
        if not 1 <= wire <= count:
            raise ConfigError(f"sweep case {case['run_id']}: wire {wire}, but the arresting gear has wires 1 to "
                              f"{count}; narrow the sweep's wire range")


def sweep_config(cfg: Config, settings: dict) -> Config:
    """cfg with a sweep's time limit and sample interval (its settings' time_limit_s and
    sample_interval_s), as each of its runs is made."""
    cfg = cfg.with_value("scenario", "arrest.time_limit_s", float(settings["time_limit_s"]))
    return cfg.with_value("scenario", "arrest.log_interval_s", float(settings["sample_interval_s"]))


def run_case(cfg: Config, case: dict, settings: dict) -> dict:
    """Run one case (kind, conditions) of a sweep; settings: time_limit_s, sample_interval_s,
    snapshot_interval_s, touchdown_lead_m. Returns {"status": "done", "record": ...} or
    {"status": "failed", "error": ...}."""
    kind, cond = case["kind"], case["conditions"]
    t0 = time.perf_counter()
    cfg = sweep_config(cfg, settings)
    try:
        cfg, run = landing_run(cfg, cond, settings) if kind == "landing" else _run_component(cfg, kind, cond, settings)
        result = run.run()
    except (RuntimeError, ValueError) as exc:  # FEMConvergenceError, no trim, a model the builders refuse
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "wall_s": time.perf_counter() - t0}
    return {"status": "done", "record": _record(result, run, cfg), "wall_s": time.perf_counter() - t0}


def _cols(log: np.ndarray, names) -> np.ndarray:
    return np.ascontiguousarray(log[:, [COL[n] for n in names]])


def _record(result, run: ArrestRun, cfg: Config) -> dict:
    """The run as named arrays (columns in attributes) and its summary."""
    log = result.log
    arrays = {
        "t_s": np.ascontiguousarray(log[:, COL["t_s"]]),
        "airframe/state": (_cols(log, AIRFRAME_COLUMNS), AIRFRAME_COLUMNS),
        "diagnostics": (_cols(log, DIAGNOSTICS), DIAGNOSTICS),
        "energy": (_cols(log, ENERGY), ENERGY),
    }
    parts = run.parts
    links = {}  # the same data seen from another component's interface (HDF5 hard links, no copy)
    for gear in GEAR_NAMES:
        if gear in parts:
            arrays[f"interface/{gear}/wrench"] = (_cols(log, [f"{gear}_on_airframe_{q}" for q in WRENCH]), WRENCH)
            links[f"interface/{gear}/airframe"] = "airframe/state"
    if "hook" in parts:
        arrays["interface/hook/throat"] = (_cols(log, THROAT_COLUMNS), THROAT_COLUMNS)
        arrays["interface/hook/wrench"] = (_cols(log, [f"hook_on_airframe_{q}" for q in WRENCH]), WRENCH)
        arrays["interface/hook/throat_force"] = (_cols(log, ("hook_fx_N", "hook_fy_N", "hook_fz_N")),
                                                 ("fx_N", "fy_N", "fz_N"))
        if run.throat_force is not None:  # the prescribed pull (hook-alone runs)
            pull = np.array([run.throat_force(t) for t in arrays["t_s"]])
            arrays["interface/hook/throat_force"] = (pull, ("fx_N", "fy_N", "fz_N"))
        links["interface/hook/airframe"] = "airframe/state"
    if "wire" in parts:
        links["interface/arresting_gear/throat"] = "interface/hook/throat"
        links["interface/arresting_gear/throat_force"] = "interface/hook/throat_force"
    for k, seg in enumerate(result.snapshots):
        for name, value in seg.arrays.items():
            arrays[f"snapshots/{k}/{name}"] = value
    segments = [{"wire": seg.wire_index + 1, "node_ranges": {p: list(r) for p, r in seg.node_ranges.items()}}
                for seg in result.snapshots]
    return {"arrays": arrays, "links": links, "summary": result.summary, "parts": list(parts), "segments": segments,
            "case_model_hash": cfg.digest()}
