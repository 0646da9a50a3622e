"""Prescribed airframe motion for the component runs: randomised, smooth, landing-like paths that
the gear, the hook or the arresting gear are driven along without the flight model, so that each
component's training data cover its envelope and not only the coupled landings' trajectories.

Frame: the full-order model's landing-area frame (x along the landing axis from the ramp, y to
starboard, z down; deck at z = 0). The path is a function of time only (the component's reaction
does not feed back), given by its conditions:
- forward speed `speed_mps` until the run-out starts at `runout_start_s`, then v(s) = V0 sqrt(1 -
  (s/D)^p) over the run-out distance s (D = `runout_m`, p = `runout_shape`): an arrestment-like
  deceleration that stops at D;
- height: descent at `sink_rate_mps` from `clearance_m` above contact, then an exponential levelling
  off over `compression_m` (the gear's stroke taken), plus a heave oscillation (`heave_amp_m`,
  `heave_period_s`);
- attitude: `pitch_deg`, `roll_deg`, `yaw_deg`, each with a slow oscillation of `wobble_deg`;
- lateral offset `off_centre_m` and drift `drift_mps`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from fullorder.arrest import BodyState

PATH_KEYS = ("speed_mps", "runout_start_s", "runout_m", "runout_shape", "clearance_m", "sink_rate_mps",
             "compression_m", "heave_amp_m", "heave_period_s", "pitch_deg", "roll_deg", "yaw_deg", "wobble_deg",
             "off_centre_m", "drift_mps", "path_seed")


class PrescribedPath:
    """airframe(t, dt, wrench) -> BodyState at t + dt (the partitioned seam, the wrench ignored).
    contact_body_m: the contact point that meets the deck (tire bottom with the strut extended, or
    the hook point), body frame; x0_m: the CG's start along the landing axis."""

    def __init__(self, cond: dict, contact_body_m, x0_m: float):
        self.c = cond
        rng = np.random.default_rng(int(cond["path_seed"]))
        self.phase = rng.uniform(0.0, 2.0 * math.pi, 4)
        self.wobble_period_s = rng.uniform(0.4, 1.5, 3)
        r0 = Rotation.from_euler("ZYX", np.radians([cond["yaw_deg"], cond["pitch_deg"], cond["roll_deg"]])).as_matrix()
        self.contact_z_m = float((r0 @ np.asarray(contact_body_m, float))[2])  # below the CG, frame z
        self.x0_m = x0_m
        self.t_contact = cond["clearance_m"] / cond["sink_rate_mps"]
        self.x, self.s, self.t = x0_m, 0.0, 0.0

    def _speed(self) -> float:
        c = self.c
        if self.t < c["runout_start_s"]:
            return c["speed_mps"]
        frac = min(1.0, (self.s / c["runout_m"]) ** c["runout_shape"])
        return c["speed_mps"] * math.sqrt(max(1.0 - frac, 0.0))

    def _height(self, t: float) -> tuple[float, float]:
        """CG depth z [m, down] and its rate [m/s]."""
        c = self.c
        w0, tc = c["sink_rate_mps"], self.t_contact
        z_contact = -self.contact_z_m     # CG depth when the lowest point touches the deck
        if t < tc:
            z, w = z_contact - c["clearance_m"] + w0 * t, w0
        else:
            tau = c["compression_m"] / w0
            e = math.exp(-(t - tc) / tau)
            z, w = z_contact + c["compression_m"] * (1.0 - e), w0 * e
            om = 2.0 * math.pi / c["heave_period_s"]
            ramp = 1.0 - e
            z += c["heave_amp_m"] * ramp * math.sin(om * (t - tc) + self.phase[0])
            w += c["heave_amp_m"] * (ramp * om * math.cos(om * (t - tc) + self.phase[0])
                                      + e / tau * math.sin(om * (t - tc) + self.phase[0]))
        return z, w

    def _attitude(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Euler angles (roll, pitch, yaw) [rad] and their rates."""
        c = self.c
        base = np.radians([c["roll_deg"], c["pitch_deg"], c["yaw_deg"]])
        om = 2.0 * math.pi / self.wobble_period_s
        amp = math.radians(c["wobble_deg"])
        ang = base + amp * np.sin(om * t + self.phase[1:]) - amp * np.sin(self.phase[1:])  # base at t = 0
        rate = amp * om * np.cos(om * t + self.phase[1:])
        return ang, rate

    def state(self, t: float) -> BodyState:
        c = self.c
        z, w = self._height(t)
        ang, rate = self._attitude(t)
        r = Rotation.from_euler("ZYX", ang[::-1]).as_matrix()
        # Angular velocity (frame) from the ZYX Euler rates.
        phi, th, psi = ang
        p_b = rate[0] - math.sin(th) * rate[2]
        q_b = math.cos(phi) * rate[1] + math.sin(phi) * math.cos(th) * rate[2]
        r_b = -math.sin(phi) * rate[1] + math.cos(phi) * math.cos(th) * rate[2]
        omega = r @ np.array([p_b, q_b, r_b])
        y = c["off_centre_m"] + c["drift_mps"] * t
        v = self._speed()
        return BodyState(np.array([self.x, y, z]), np.array([v, c["drift_mps"], w]), r, omega)

    def start(self) -> BodyState:
        return self.state(0.0)

    def __call__(self, t: float, dt: float, wrench: np.ndarray) -> BodyState:
        v0 = self._speed()
        self.t = t + dt
        if self.t >= self.c["runout_start_s"]:
            self.s += v0 * dt
        self.x += v0 * dt
        return self.state(self.t)


THROAT_KEYS = ("throat_force_kN", "throat_force_on_s", "throat_force_rise_s", "throat_force_elevation_deg",
               "throat_force_azimuth_deg")


class ThroatForce:
    """throat_force(t) -> (3,) N: a pull on the hook's throat standing in for the cable (hook-alone
    runs): ramps up from `throat_force_on_s` over `throat_force_rise_s` to `throat_force_kN`, aft and
    down at `throat_force_elevation_deg` below the deck plane, `throat_force_azimuth_deg` to starboard."""

    def __init__(self, cond: dict):
        el, az = math.radians(cond["throat_force_elevation_deg"]), math.radians(cond["throat_force_azimuth_deg"])
        self.direction = np.array([-math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        self.c = cond

    def __call__(self, t: float) -> np.ndarray:
        c = self.c
        x = (t - c["throat_force_on_s"]) / c["throat_force_rise_s"]
        ramp = 0.0 if x <= 0.0 else 1.0 if x >= 1.0 else 0.5 - 0.5 * math.cos(math.pi * x)
        return c["throat_force_kN"] * 1e3 * ramp * self.direction
