"""The debrief of a pass: glide-slope and line-up RMS errors on the descent (glide-path capture to
the threshold), sink rate at touchdown (the first tire on the deck, relative to the deck), the
outcome (wire caught, bolter, wave-off) and the peak loads."""

from __future__ import annotations

import math

import numpy as np

from ..control.interface import OBS_LATERAL
from ..runtime.plant import AIRBORNE, TRAP, TRUTH
from ..scenario.phases import PHASE_DESCENT
from .modes import glide_path_error_m

_TIRES = slice(TRUTH["tire_nose_N"], TRUTH["tire_main_right_N"] + 1)


class Debrief:
    def __init__(self, beam_tan: float):
        self.beam_tan = beam_tan
        self.sum_gs2 = self.sum_lu2 = 0.0
        self.n = 0
        self.sink_mps = None
        self.waveoff_t_s = None

    def frame(self, plant) -> None:
        if plant.phase == AIRBORNE and plant.sim.state.phase[0] >= PHASE_DESCENT:
            obs = plant.obs
            self.sum_gs2 += glide_path_error_m(obs, self.beam_tan) ** 2
            self.sum_lu2 += float(obs[OBS_LATERAL]) ** 2
            self.n += 1
        elif plant.phase == TRAP and self.sink_mps is None and np.any(plant.truth[_TIRES] > 0.0):
            self.sink_mps = float(plant.truth[TRUTH["vd_mps"]] - plant.ship_vel[2])

    def report(self, plant) -> dict:
        s = plant.summary()
        n = max(self.n, 1)
        outcome = ("wave-off" if self.waveoff_t_s is not None and not s.get("engaged") else
                   f"wire {s['wire']}" if s.get("engaged") else plant.outcome)
        return {
            "outcome": outcome, "waveoff_t_s": self.waveoff_t_s,
            "glide_slope_rms_m": math.sqrt(self.sum_gs2 / n) if self.n else None,
            "lineup_rms_m": math.sqrt(self.sum_lu2 / n) if self.n else None,
            "sink_rate_at_touchdown_mps": self.sink_mps,
            **{k: s.get(k) for k in ("peak_hook_load_kN", "peak_nlg_kN", "peak_mlg_left_kN", "peak_mlg_right_kN",
                                     "stopping_distance_m")},
        }


def debrief_text(d: dict) -> str:
    f = lambda v, unit, fmt=".2f": "--" if v is None else f"{v:{fmt}} {unit}"  # noqa: E731
    text = (f"debrief: {d['outcome']}; glide slope RMS {f(d['glide_slope_rms_m'], 'm')}, line-up RMS "
            f"{f(d['lineup_rms_m'], 'm')}, sink at touchdown {f(d['sink_rate_at_touchdown_mps'], 'm/s')}")
    if d.get("peak_hook_load_kN"):
        text += (f"; peak hook load {d['peak_hook_load_kN']:.0f} kN, tires nose {d['peak_nlg_kN']:.0f}, "
                 f"main {d['peak_mlg_left_kN']:.0f} / {d['peak_mlg_right_kN']:.0f} kN")
    return text
