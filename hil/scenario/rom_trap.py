"""The trap with a ROM backend: the flight model's RK4 airframe (as in the partitioned full-order
form) with the ground ROMs' wrench, at the ROM frame rate, from the handover until the aircraft stops,
bolters or reaches the time limit. The log has the full-order trap's channels (fullorder.arrest
CHANNELS; what a ROM does not model stays zero), so both backends share the summary and the plots.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from fullorder.arrest import CHANNELS, COL, GEAR_NAMES, ArrestResult, arrest_summary, build_model
from numba import njit

from rom.features import COMPONENTS, euler_angles
from rom.lumped.hook_stress import N_STRESS_INPUTS
from rom.runtime import (DIAGNOSTICS, FRAME_S, arresting_gear_line, arresting_gear_line_width, envelope_report, for_case,
                         ground_frame, new_ground_state)

from ..airframe.dynamics import airframe_rk4_step
from ..airframe.model import build_airframe
from ..airframe.propulsion import spool
from ..airframe.rigid_body import QUAT, VEL
from ..config import Config, ConfigError
from ..frames import quat_to_dcm
from .arrest import FlightModelLoads, Handover, arrest_setup

ROM_FRAME_S = FRAME_S


_ATTACHED: dict[str, tuple[float, np.ndarray]] = {}  # configuration digest -> _attached_share


def _attached_share(cfg: Config, handover: Handover) -> tuple[float, np.ndarray]:
    """Mass [kg] and inertia about the CG [kg m^2, body frame] of the gears' unsprung parts and the
    hook, which the gear ROMs and the lumped hook carry (the full-order model's split, so both
    backends fly the same airframe).
    A property of the configuration alone (the body-frame share does not depend on the pose: tested),
    so it is built once per configuration."""
    key = cfg.digest()
    if key not in _ATTACHED:
        try:
            built = build_model(arrest_setup(cfg), handover.pose, -1, 0.0, True, parts=(*GEAR_NAMES, "hook"))
        except ValueError as exc:  # geometry or parameters the builders reject
            raise ConfigError(f"full-order model (the ROM backend takes its gear masses): {exc}") from None
        r0 = handover.pose.attitude
        _ATTACHED[key] = (built.attached_mass_kg, r0.T @ built.attached_inertia @ r0)
    return _ATTACHED[key]


# Log columns the compiled loop fills: the ROMs' diagnostics (rom.runtime.DIAGNOSTICS order) and
# each component's wrench on the airframe.
_DIAG_COLS = np.array([COL.get(n, -1) for n in DIAGNOSTICS], dtype=np.int64)
_WRENCH_COLS = np.array([COL[f"{'hook' if c == 'arrest' else c}_on_airframe_fx_N"] for c in COMPONENTS], dtype=np.int64)
_C_T, _C_X, _C_ROLL, _C_P, _C_QUAT, _C_WIRE, _C_ENGAGED = (COL[c] for c in ("t_s", "x_m", "roll_rad", "p_rps", "quat_w",
                                                                            "wire", "engaged"))
# The lumped hook's: the throat's place and velocity, the cables' pull on it, the shank's swing.
_THROAT_COLS = np.array([COL[c] for c in ("throat_x_m", "throat_y_m", "throat_z_m", "throat_vx_mps", "throat_vy_mps",
                                          "throat_vz_mps")], dtype=np.int64)
_C_PULL, _C_HOOK_YAW = COL["hook_fx_N"], COL["hook_yaw_rad"]
STOPPED, BOLTER, TIME_LIMIT, DIVERGED = 0, 1, 2, 3
# Beyond these a trap has blown up though its numbers are still finite (an explicit step past its
# stability limit grows by orders of magnitude a frame, and reaches inf only after tens of frames):
DIVERGED_SPEED_MPS = 340.0     # the airframe's speed, the speed of sound (a trap starts below 90 m/s)
DIVERGED_FORCE_N = 1.0e8       # the ground's force on the airframe, 100 times a trap's largest hook load
OUTCOMES = ("stopped", "bolter", "time limit", "diverged")


@njit(cache=True, error_model="numpy")
def _log_row(out, t, x13, r, diag, component_wrench, wire, engaged, hook_angle, throat, pull):
    """A log row (CHANNELS) at time t [s]: the airframe state x13 with attitude r and the ROMs'
    frame (GroundState.diag, .component_wrench, .wire, .engaged, and the hook's .hook.angle,
    .hook.throat, .hook_force; its arrays, not the state: a NamedTuple passed to a compiled call
    counts a reference per array in it)."""
    out[_C_T] = t
    for i in range(6):
        out[_C_X + i] = x13[i]
    roll, pitch, yaw = euler_angles(r)
    out[_C_ROLL], out[_C_ROLL + 1], out[_C_ROLL + 2] = roll, pitch, yaw
    for i in range(3):
        out[_C_P + i] = x13[10 + i]
    for i in range(4):
        out[_C_QUAT + i] = x13[6 + i]
    for i in range(_DIAG_COLS.shape[0]):
        if _DIAG_COLS[i] >= 0:
            out[_DIAG_COLS[i]] = diag[i]
    for c in range(4):
        for i in range(6):
            out[_WRENCH_COLS[c] + i] = component_wrench[c, i]
    out[_C_WIRE] = wire[0] + 1
    out[_C_ENGAGED] = engaged[0]
    for i in range(6):
        out[_THROAT_COLS[i]] = throat[i]
    for i in range(3):
        out[_C_PULL + i] = pull[i]
    out[_C_HOOK_YAW] = -hook_angle[2]  # the full-order log's: about the hinge's axis, + toward body -y


@njit(cache=True)
def _log_stress_inputs(out, row, inputs):
    """The hook's stress inputs (LumpedHookState.stress_inputs) into row `row` of out (a call of its
    own: copied inline, the trap's loop ran at half its speed)."""
    for i in range(inputs.shape[0]):
        out[row, i] = inputs[i]


class TrapScratch(NamedTuple):
    """Preallocated work of the trap's frame."""
    x13: np.ndarray      # (13,) airframe state in the ROMs' layout (rom/features.py)
    r: np.ndarray        # (3, 3) body -> landing-area frame
    ext: np.ndarray      # (6,) the ground wrench, body frame
    dcm: np.ndarray      # (3, 3)
    coef: np.ndarray     # (6,)
    wrench: np.ndarray   # (6,)
    work: tuple          # RK4 stages, 5 x (13,)
    events: np.ndarray   # (6,) t_engage, x_engage, v_engage, t_stop, outcome, frames


def new_trap_scratch() -> TrapScratch:
    events = np.full(6, np.nan)
    return TrapScratch(np.zeros(13), np.zeros((3, 3)), np.zeros(6), np.zeros((3, 3)), np.zeros(6), np.zeros(6),
                       tuple(np.zeros(13) for _ in range(5)), events)


CONTINUE = -1


@njit(cache=True, inline="always")
def trap_inputs(x, x13, r):
    """The ROMs' inputs of the airframe state x (flight model layout, landing-area frame): x13 (13,
    rom/features layout) and its attitude r (body -> frame). The frame is then
    rom.runtime.ground_frame(rom, ground, t, x13, r), called by the loop itself (it takes the
    model's and the state's arrays out once)."""
    quat_to_dcm(x, QUAT, r)
    for i in range(3):
        x13[i] = x[i]
        x13[3 + i] = r[i, 0] * x[VEL] + r[i, 1] * x[VEL + 1] + r[i, 2] * x[VEL + 2]
    for i in range(7):
        x13[6 + i] = x[QUAT + i]


@njit(cache=True, inline="always")
def trap_outcome(t, x13, wrench, engaged, ev, stop_speed, length_m):
    """After the ROMs' frame at time t after the handover (wrench: GroundState.wrench, engaged:
    GroundState.engaged): engagement into ev (TrapScratch.events); returns the outcome (STOPPED,
    BOLTER, DIVERGED: a state or wrench not finite, or past DIVERGED_SPEED_MPS or DIVERGED_FORCE_N)
    or CONTINUE."""
    if np.isnan(ev[0]) and engaged[0] == 1:
        ev[0], ev[1] = t, x13[0]
        ev[2] = math.sqrt(x13[3] ** 2 + x13[4] ** 2 + x13[5] ** 2)
    finite = True
    for i in range(13):
        finite = finite and math.isfinite(x13[i])
    for i in range(6):
        finite = finite and math.isfinite(wrench[i])
    if not finite or x13[3] ** 2 + x13[4] ** 2 + x13[5] ** 2 > DIVERGED_SPEED_MPS ** 2 or \
            wrench[0] ** 2 + wrench[1] ** 2 + wrench[2] ** 2 > DIVERGED_FORCE_N ** 2:
        return DIVERGED
    if not np.isnan(ev[0]) and x13[3] < stop_speed:
        ev[3] = t
        return STOPPED
    if np.isnan(ev[0]) and x13[0] > length_m:
        return BOLTER
    return CONTINUE


@njit(cache=True, inline="always")
def trap_advance(af, wrench, surfaces, wind, x, thrust, throttle, dt, t, sc):
    """One RK4 step of the airframe with the ground wrench (GroundState.wrench, frame) of the last
    ROM frame; returns the engine's new thrust [N]."""
    thrust = spool(thrust, throttle, af.thrust_mil, af.spool_tau, dt)
    r, ext = sc.r, sc.ext
    for i in range(3):  # the ground wrench into the body frame
        ext[i] = r[0, i] * wrench[0] + r[1, i] * wrench[1] + r[2, i] * wrench[2]
        ext[3 + i] = r[0, i] * wrench[3] + r[1, i] * wrench[4] + r[2, i] * wrench[5]
    airframe_rk4_step(t, x, dt, (af, surfaces, thrust, wind, ext, sc.dcm, sc.coef, sc.wrench), sc.work)
    return thrust


@njit(cache=True, error_model="numpy")
def _trap_loop(rom, st, af, surfaces, wind, x, thrust, throttle, dt, n_max, stride, stop_speed, length_m, log, lines,
               stress_inputs, sc):
    """The trap, compiled: per frame the ROMs' wrench at the airframe's state, then one RK4 step of
    the airframe with it; at each log row the cables' state into lines (arresting_gear_line) and the
    hook's stress inputs into stress_inputs (LumpedHookState.stress_inputs). Returns the log rows
    written; sc.events holds the outcome and frames."""
    rows, outcome = 0, TIME_LIMIT
    sc.events[0] = np.nan
    k = 0
    # The state's arrays taken out once (a NamedTuple's field read in the loop costs a reference count
    # per array in it).
    x13, r, ev = sc.x13, sc.r, sc.events
    diag, cw, wrench, engaged, wire = st.diag, st.component_wrench, st.wrench, st.engaged, st.wire
    hook_angle, throat, pull, hook_inputs = st.hook.angle, st.hook.throat, st.hook_force, st.hook.stress_inputs
    gear_m, gear_s = rom.arresting_gear, st.gear
    for k in range(n_max + 1):
        t = k * dt
        trap_inputs(x, x13, r)
        ground_frame(rom, st, t, x13, r)
        code = trap_outcome(t, x13, wrench, engaged, ev, stop_speed, length_m)
        done = code != CONTINUE
        if done:
            outcome = code
        if k % stride == 0 or done or k == n_max:
            _log_row(log[rows], t, x13, r, diag, cw, wire, engaged, hook_angle, throat, pull)
            arresting_gear_line(gear_m, gear_s, lines[rows])
            _log_stress_inputs(stress_inputs, rows, hook_inputs)
            rows += 1
        if done or k == n_max:
            break
        thrust = trap_advance(af, wrench, surfaces, wind, x, thrust, throttle, dt, t, sc)
    sc.events[4], sc.events[5] = outcome, k + 1
    return rows


class TrapSetup(NamedTuple):
    """What the ROM trap starts from: the airframe less the ground components' share, the flight
    state at the handover (flight model layout, landing-area frame), the ROMs with this case's
    arresting gear and their fresh state."""
    rom: object             # rom.runtime.GroundRom
    airframe: object
    x: np.ndarray
    ground: object          # rom.runtime.GroundState
    surfaces: np.ndarray    # (4,) rad, locked
    wind: np.ndarray        # (3,) air velocity, landing-area frame [m/s]
    thrust_N: float
    throttle: float


def lumped_build_error(exc: ValueError) -> ConfigError:
    """The configuration error of a full-order builder's refusal while building the lumped components."""
    return ConfigError(f"full-order model (the ROM backend builds its lumped gears and hook from it): {exc}")


def trap_setup(cfg: Config, handover: Handover, rom) -> TrapSetup:
    af = build_airframe(cfg)
    flight = FlightModelLoads(af, handover, cfg.scenario["arrest"]["throttle"])
    mass, inertia = _attached_share(cfg, handover)
    rest = af.inertia - inertia
    af = af._replace(mass=af.mass - mass, inertia=rest, inertia_inv=np.linalg.inv(rest))
    yaw0 = math.atan2(handover.pose.attitude[1, 0], handover.pose.attitude[0, 0])
    try:
        rom = for_case(rom, arrest_setup(cfg), yaw0)
    except ValueError as exc:  # geometry or parameters the full-order builders reject
        raise lumped_build_error(exc) from None
    ground = new_ground_state(rom, yaw0, cfg.arresting_gear["engine"]["weight_setting_kg"])
    return TrapSetup(rom, af, flight.x.copy(), ground, np.asarray(handover.surfaces, float),
                     np.asarray(flight.wind, float),
                     float(handover.thrust_N), float(cfg.scenario["arrest"]["throttle"]))


def run_trap_rom(cfg: Config, handover: Handover, rom, progress=None) -> ArrestResult:
    """The trap with the ground ROMs `rom` (rom.runtime.GroundRom), compiled from the handover to
    the end. The summary carries the envelope monitor's report under "envelope"."""
    su = trap_setup(cfg, handover, rom)
    a = cfg.scenario["arrest"]
    dt = ROM_FRAME_S
    n_max = int(round(a["time_limit_s"] / dt))
    stride = max(1, int(round(a["log_interval_s"] / dt)))
    log = np.zeros((n_max // stride + 2, len(CHANNELS)))
    lines = np.zeros((log.shape[0], arresting_gear_line_width(su.rom.arresting_gear)))
    stress_inputs = np.zeros((log.shape[0], N_STRESS_INPUTS))
    sc = new_trap_scratch()
    wall0 = time.perf_counter()
    rows = _trap_loop(su.rom, su.ground, su.airframe, su.surfaces, su.wind, su.x, su.thrust_N, su.throttle, dt, n_max,
                      stride, float(a["stop_speed_mps"]), float(cfg.carrier["deck"]["landing_area_length_m"]), log, lines,
                      stress_inputs, sc)
    wall = time.perf_counter() - wall0
    events, st = sc.events, su.ground
    if progress is not None:
        progress(events[5] * dt, a["time_limit_s"])
    log = np.nan_to_num(log[:rows], nan=0.0, posinf=0.0, neginf=0.0)
    engaged = not math.isnan(events[0])
    t_stop = None if math.isnan(events[3]) else float(events[3])
    summary = arrest_summary(log, float(events[0]) if engaged else None, float(events[1]) if engaged else None,
                             float(events[2]) if engaged else None, t_stop, OUTCOMES[int(events[4])], wall, 0)
    summary.update(mass_kg=cfg.aircraft["mass"]["mass_kg"], energy_balance_error=None, dofs=None,
                   envelope=envelope_report(st, float(events[0]) if engaged else None, dt), frames=int(events[5]),
                   frame_s=dt)
    return ArrestResult(summary, log, arrest_setup(cfg), lines=lines[:rows], hook_stress_inputs=stress_inputs[:rows])
