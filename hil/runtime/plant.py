"""The HIL plant: the default scenario one physics frame at a time, driven by outside commands.

Airborne (RK4 airframe, deck motion, air wake) with the commands it is given, until the engagement
threshold; then the trap with the ground ROMs (surfaces locked as at the threshold, the engine to
the arrest throttle: hil/scenario/rom_trap.py's frame) until the aircraft stops, bolters or the
trap's time limit passes. Without a ground backend the run ends at the threshold.

Each frame refreshes `truth` (TRUTH layout, earth frame NED, body frame FRD): what the links publish
and the sensors sample. In the trap the model's landing-area frame moves with the ship's velocity at
the threshold, so NED = origin + v_ship (t - t_threshold) + R_ln p.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from rom.handle import new_handle
from rom.runtime import ground_frame

from ..airframe.dynamics import airframe_wrench
from ..airframe.rigid_body import QUAT, RATE, VEL
from ..config import Config, ConfigError
from ..frames import dcm_to_quat
from ..scenario.arrest import _rz, handover_from_approach
from ..scenario.build import build_approach
from ..scenario.phases import PHASE_BOLTER, PHASE_DESCENT, PHASE_THRESHOLD
from ..scenario.rom_trap import (BOLTER, CONTINUE, DIVERGED, ROM_FRAME_S, STOPPED, new_trap_scratch, trap_advance,
                                 trap_inputs, trap_outcome, trap_setup)
from ..scenario.simulation import airborne_frame

TRUTH_CHANNELS = (
    "t_s", "north_m", "east_m", "down_m", "vn_mps", "ve_mps", "vd_mps", "qw", "qx", "qy", "qz",
    "p_rps", "q_rps", "r_rps", "fx_mps2", "fy_mps2", "fz_mps2", "airspeed_mps", "alpha_rad", "beta_rad",
    "hook_load_N", "tire_nose_N", "tire_main_left_N", "tire_main_right_N", "wire", "engaged",
)
TRUTH = {n: i for i, n in enumerate(TRUTH_CHANNELS)}
N_TRUTH = len(TRUTH_CHANNELS)
_POS, _VEL, _Q, _W, _F, _AIR = 1, 4, 7, 11, 14, 17
_LOADS = TRUTH["hook_load_N"]

AIRBORNE, TRAP, ENDED = "airborne", "trap", "ended"


@njit(cache=True, inline="always")
def airborne_truth(model, st, out):
    """TRUTH of the airborne simulation state st."""
    af, x, dcm = model.airframe, st.x, st.dcm
    speed, alpha, beta = airframe_wrench(af, x, st.surfaces, st.thrust[0], st.wind_n, dcm, st.coef, st.wrench)
    out[0] = st.t[0]
    for i in range(3):
        out[_POS + i] = x[i]
        out[_VEL + i] = dcm[i, 0] * x[VEL] + dcm[i, 1] * x[VEL + 1] + dcm[i, 2] * x[VEL + 2]
        out[_W + i] = x[RATE + i]
        out[_F + i] = (st.wrench[i] + st.ext[i]) / af.mass
    for i in range(4):
        out[_Q + i] = x[QUAT + i]
    out[_AIR], out[_AIR + 1], out[_AIR + 2] = speed, alpha, beta
    for i in range(_LOADS, out.shape[0]):
        out[i] = 0.0


@njit(cache=True, error_model="numpy")
def _initial_truth(model, st, out):
    airborne_truth(model, st, out)


@njit(cache=True, error_model="numpy")
def airborne_step(model, st, cmd, out):
    """One airborne frame with the commands cmd, then its TRUTH into out (one compiled call: each
    call from Python pays for unpacking the model and the state). Returns False if it blew up."""
    for i in range(cmd.shape[0]):
        st.cmd[i] = cmd[i]
    finite = airborne_frame(model, st)
    if finite:
        airborne_truth(model, st, out)
    return finite


@njit(cache=True, error_model="numpy")
def trap_step(rom, ground, af, surfaces, wind, x, thrust, throttle, dt, k, sc, stop_speed, length_m, t0, r_ln, origin,
              ship_vel, diag_cols, out):
    """Trap frame k (time k dt after the threshold at t0): the ROMs at the state, then the airframe's
    RK4 step, then TRUTH into out. thrust: (1,) N, advanced in place. Returns rom_trap's outcome
    code or CONTINUE."""
    t = k * dt
    trap_inputs(x, sc.x13, sc.r)
    ground_frame(rom, ground, t, sc.x13, sc.r)
    code = trap_outcome(t, sc.x13, ground.wrench, ground.engaged, sc.events, stop_speed, length_m)
    if code == CONTINUE:
        thrust[0] = trap_advance(af, ground.wrench, surfaces, wind, x, thrust[0], throttle, dt, t, sc)
    t_since = (k + 1) * dt
    trap_truth(af, ground, x, surfaces, wind, thrust[0], t0 + t_since, t_since, r_ln, origin, ship_vel, sc, diag_cols,
               out)
    return code


@njit(cache=True, error_model="numpy")
def trap_step_handle(h, k, out):
    """trap_step on a rom.handle Handle: model (rom, af, surfaces, wind, throttle, dt, stop_speed,
    length_m, t0, r_ln, origin, ship_vel, diag_cols), state (ground, x, thrust, sc); one object to
    unbox per frame instead of every array."""
    rom, af, surfaces, wind, throttle, dt, stop_speed, length_m, t0, r_ln, origin, ship_vel, diag_cols = h.model
    ground, x, thrust, sc = h.state
    return trap_step(rom, ground, af, surfaces, wind, x, thrust, throttle, dt, k, sc, stop_speed, length_m, t0, r_ln,
                     origin, ship_vel, diag_cols, out)


@njit(cache=True, inline="always")
def trap_truth(af, ground, x, surfaces, wind, thrust, t_s, t_since, r_ln, origin, ship_vel, sc, diag_cols, out):
    """TRUTH of the trap's state x (landing-area frame) t_since [s] after the threshold."""
    r = sc.dcm
    speed, alpha, beta = airframe_wrench(af, x, surfaces, thrust, wind, r, sc.coef, sc.wrench)
    out[0] = t_s
    rn = sc.r  # body -> NED, in the scratch's attitude matrix (the next trap frame recomputes it)
    for i in range(3):
        for j in range(3):
            rn[i, j] = r_ln[i, 0] * r[0, j] + r_ln[i, 1] * r[1, j] + r_ln[i, 2] * r[2, j]
    for i in range(3):
        out[_POS + i] = origin[i] + ship_vel[i] * t_since + r_ln[i, 0] * x[0] + r_ln[i, 1] * x[1] + r_ln[i, 2] * x[2]
        out[_VEL + i] = ship_vel[i] + rn[i, 0] * x[VEL] + rn[i, 1] * x[VEL + 1] + rn[i, 2] * x[VEL + 2]
        out[_W + i] = x[RATE + i]
        gw = r[0, i] * ground.wrench[0] + r[1, i] * ground.wrench[1] + r[2, i] * ground.wrench[2]  # ground force, body
        out[_F + i] = (sc.wrench[i] + gw) / af.mass
    q = sc.coef[:4]
    dcm_to_quat(rn, q)
    for i in range(4):
        out[_Q + i] = q[i]
    out[_AIR], out[_AIR + 1], out[_AIR + 2] = speed, alpha, beta
    for i in range(4):
        out[_LOADS + i] = ground.diag[diag_cols[i]]
    out[_LOADS + 4] = ground.wire[0] + 1
    out[_LOADS + 5] = ground.engaged[0]


@dataclass
class PlantEvent:
    t_s: float
    name: str
    detail: str = ""


@dataclass
class HilPlant:
    """The scenario as a plant: `step(cmd)` advances one physics frame (dt) with the commands cmd
    (N_CMD: elevator, aileron, rudder, flap [rad], throttle); `truth` and `obs` describe the state."""
    cfg: Config
    rom: object = None                  # hil.roms.LoadedRom, or None: end at the threshold
    phase: str = AIRBORNE
    outcome: str | None = None          # once ENDED: threshold, bolter, stopped, time limit, diverged
    events: list = field(default_factory=list)
    frames: int = 0

    def __post_init__(self):
        self.sim = build_approach(self.cfg)
        self.dt = self.sim.model.dt
        if self.rom is not None and abs(self.dt - ROM_FRAME_S) > 1e-12:
            raise ConfigError(f"scenario.toml: key 'approach.dt_s': {self.dt} s; the ROM backend's frame is "
                              f"{ROM_FRAME_S} s, so the physics step must be too")
        self.truth = np.zeros(N_TRUTH)
        self.trim_cmd = self.sim.state.cmd.copy()
        self._captured = False
        _initial_truth(self.sim.model, self.sim.state, self.truth)

    @property
    def obs(self) -> np.ndarray:
        """The flight controller's observation (hil.control.interface), current through the threshold."""
        return self.sim.state.obs

    @property
    def t_s(self) -> float:
        return float(self.truth[0])

    def step(self, cmd: np.ndarray) -> None:
        if self.phase == AIRBORNE:
            self._airborne(cmd)
        elif self.phase == TRAP:
            self._trap()
        self.frames += 1

    def _end(self, outcome: str) -> None:
        self.phase, self.outcome = ENDED, outcome
        self.events.append(PlantEvent(self.t_s, outcome))

    def _airborne(self, cmd: np.ndarray) -> None:
        m, st = self.sim.model, self.sim.state
        finite = airborne_step(m, st, cmd, self.truth)
        if not self._captured and st.phase[0] >= PHASE_DESCENT:
            self._captured = True
            self.events.append(PlantEvent(float(st.t[0]), "glide path captured"))
        if not finite:
            self._end("diverged")
        elif st.phase[0] == PHASE_BOLTER:
            self._end("bolter")
        elif st.phase[0] == PHASE_THRESHOLD:
            self.events.append(PlantEvent(float(st.t[0]), "threshold", f"hook {st.hook_deck[0]:.1f} m past the ramp"))
            if self.rom is None:
                self._end("threshold")
            else:
                self._start_trap()

    def _start_trap(self) -> None:
        from rom.runtime import DIAG

        st, carrier = self.sim.state, self.sim.model.carrier
        self.handover = handover_from_approach(self.cfg, self.sim)
        self.setup = trap_setup(self.cfg, self.handover, self.rom.model)
        self.r_ln = st.ship_dcm @ _rz(carrier.angled)
        self.origin = st.ship_pos + st.ship_dcm @ carrier.ramp
        self.ship_vel = st.ship_vel.copy()
        self.t0 = float(st.t[0])
        self.sc = new_trap_scratch()
        self.sc.events[0] = np.nan
        self.thrust = np.array([self.setup.thrust_N])
        self.k = 0
        self._engaged_said = False
        self._on_deck = [False, False, False]   # nose, main left, main right: touchdown said
        self._outside_said = np.zeros(4, dtype=bool)
        self.peaks = np.zeros(4)  # hook load, nose, main left, main right tire [N]
        self.diag_cols = np.array([DIAG["hook_load_N"], DIAG["nose_tire_N"], DIAG["main_left_tire_N"],
                                   DIAG["main_right_tire_N"]], dtype=np.int64)
        a = self.cfg.scenario["arrest"]
        self.stop_speed, self.k_max = float(a["stop_speed_mps"]), int(round(a["time_limit_s"] / self.dt))
        self.length_m = float(self.cfg.carrier["deck"]["landing_area_length_m"])
        su = self.setup
        self.trap_handle = new_handle(
            (su.rom, su.airframe, su.surfaces, su.wind, su.throttle, self.dt, self.stop_speed, self.length_m, self.t0,
             self.r_ln, self.origin, self.ship_vel, self.diag_cols), (su.ground, su.x, self.thrust, self.sc))
        self.phase = TRAP

    def _trap(self) -> None:
        su = self.setup
        code = trap_step_handle(self.trap_handle, self.k, self.truth)
        was_engaged = not math.isnan(self.sc.events[0])
        self.k += 1
        np.maximum(self.peaks, self.truth[_LOADS:_LOADS + 4], out=self.peaks)
        if not all(self._on_deck):
            for i, gear in enumerate(("nose", "main left", "main right")):
                if not self._on_deck[i] and self.truth[_LOADS + 1 + i] > 0.0:
                    self._on_deck[i] = True
                    self.events.append(PlantEvent(self.t_s, f"touchdown {gear} gear"))
        if su.ground.outside.any() and not self._outside_said.all():
            self._envelope_events()
        if was_engaged and not self._engaged_said:
            self._engaged_said = True
            self.events.append(PlantEvent(self.t0 + self.sc.events[0], "engaged",
                                          f"wire {int(su.ground.wire[0]) + 1} at {self.sc.events[2]:.1f} m/s"))
        if code == STOPPED:
            self._end("stopped")
        elif code == BOLTER:
            self._end("bolter")
        elif code == DIVERGED:
            self._end("diverged")
        elif self.k >= self.k_max:
            self._end("time limit")

    def _envelope_events(self) -> None:
        """An event the first time each ground ROM leaves the range seen in training."""
        from rom.features import COMPONENTS

        out = self.setup.ground.outside
        for c, name in enumerate(COMPONENTS):
            if out[c] > 0 and not self._outside_said[c]:
                self._outside_said[c] = True
                self.events.append(PlantEvent(self.t_s, "envelope", f"{name} ROM outside its training range"))

    def summary(self) -> dict:
        """Outcome and, after a trap, the engagement and the peak loads seen."""
        out = {"outcome": self.outcome, "phase": self.phase, "t_s": self.t_s, "frames": self.frames}
        if hasattr(self, "sc"):
            ev = self.sc.events
            engaged = not math.isnan(ev[0])
            out.update(engaged=engaged, t_threshold_s=self.t0,
                       t_engage_s=self.t0 + float(ev[0]) if engaged else None,
                       engaging_speed_mps=float(ev[2]) if engaged else None,
                       wire=int(self.setup.ground.wire[0]) + 1 if engaged else None,
                       stopping_distance_m=float(self.setup.x[0] - ev[1]) if engaged else None,
                       peak_hook_load_kN=self.peaks[0] / 1e3, peak_nlg_kN=self.peaks[1] / 1e3,
                       peak_mlg_left_kN=self.peaks[2] / 1e3, peak_mlg_right_kN=self.peaks[3] / 1e3)
        return out


def warm_up(cfg: Config, rom=None) -> None:
    """Compile (or load from numba's cache) every kernel the plant runs, before a clock starts: one
    airborne frame, then, with a ROM, one trap frame from that state."""
    p = HilPlant(cfg, rom)
    p.step(p.trim_cmd)
    if rom is not None:
        p._start_trap()
        p.step(p.trim_cmd)
