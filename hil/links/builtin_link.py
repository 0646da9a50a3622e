"""The built-in reference law as the loop's controller, in the loop's process (`tailhook hil --link
builtin`): the paper's law on the plant's observation on each link frame, answered at once -- the
scenario flown in real time (or lockstep) with no outside controller, e.g. to watch it in the rerun
view. The link interface of hil/links (InProcessLink's)."""

from __future__ import annotations

from ..control.reference_law import law_step, new_law_state
from ..runtime.plant import AIRBORNE
from .base import InProcessLink


class BuiltinLink(InProcessLink):
    name = "builtin"

    def __init__(self, settings: dict):
        self.link_div = settings["rates"]["link_divisor"]
        self.plant = None
        self.frames = 0

    def send(self, k, plant, imu, gps, state_due, link_due) -> None:
        if plant is not self.plant:
            self.plant, self.law_st, self.cmd = plant, new_law_state(), plant.trim_cmd.copy()
        if link_due and plant.phase == AIRBORNE:
            law_step(plant.sim.law, self.law_st, plant.obs, self.link_div * plant.dt, self.cmd)
            self.frames += 1

    def counters(self) -> dict:
        return {"law_frames": self.frames}
