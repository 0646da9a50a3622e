"""The pilot as the HIL loop's controller (`tailhook hil --link pilot`): in the loop's process, the
stick read at the input rate, the mode's commands computed on each link frame from the plant's
observation, a debrief at the end of each pass. The link interface of hil/links (send, receive,
timing, event, counters, close); `debriefs` holds one debrief per pass once closed."""

from __future__ import annotations

import math

import numpy as np

from ..control.reference_law import new_law_state
from ..links.base import InProcessLink
from ..runtime.plant import AIRBORNE
from .debrief import Debrief, debrief_text
from .inputs import open_input
from .modes import MODES, PilotParams, new_pilot_state, pilot_step


class PilotLink(InProcessLink):
    name = "pilot"

    def __init__(self, settings: dict, throttle_hi: float, source=None, say=print, view=None):
        ps = settings["pilot"]
        self.say, self.view = say, view
        self.link_div, self.input_div = settings["rates"]["link_divisor"], ps["input_divisor"]
        self.source = source if source is not None else open_input(ps["input"], ps, say)
        gains = np.array([[g["kp"], g["ki"], g["kd"]] for g in (ps["path_pitch_gains"], ps["alpha_throttle_gains"])])
        self.params = PilotParams(MODES.index(ps["mode"]), math.radians(ps["gamma_rate_dps"]),
                                  math.radians(ps["waveoff_climb_deg"]), throttle_hi, gains,
                                  math.radians(ps["path_pitch_limit_deg"]))
        self.plant = None
        self._debriefed = True
        self.debriefs: list[dict] = []
        self.cmd = np.zeros(5)

    def _finish_pass(self) -> None:
        if self.plant is not None and not self._debriefed:
            self._debriefed = True
            d = self.debrief.report(self.plant)
            self.debriefs.append(d)
            self.say(debrief_text(d))

    def _new_pass(self, plant) -> None:
        self._finish_pass()
        self.plant, self.law, self.law_st = plant, plant.sim.law, new_law_state()
        self.pst = new_pilot_state()
        self.cmd[:] = plant.trim_cmd
        self.debrief = Debrief(plant.sim.model.beam_tan)
        self._debriefed = False

    def send(self, k, plant, imu, gps, state_due, link_due) -> None:
        if plant is not self.plant:
            self._new_pass(plant)
        if k % self.input_div == 0:
            self.source.poll()
            if self.source.waveoff and self.debrief.waveoff_t_s is None and plant.phase == AIRBORNE:
                self.debrief.waveoff_t_s = plant.t_s
                self.pst.path[3] = 1.0
                self.say(f"t = {plant.t_s:8.3f} s  wave-off")
                if self.view is not None:
                    self.view.event(plant.t_s, "wave-off", "WARN")
        if link_due and plant.phase == AIRBORNE:
            pilot_step(self.law, self.law_st, self.params, self.pst, plant.obs, self.source.stick,
                       self.link_div * plant.dt, self.cmd)
        self.debrief.frame(plant)

    def counters(self) -> dict:
        return {"pilot_input": dict(self.source.counters), "mode": MODES[self.params.mode]}

    def close(self) -> None:
        """The last pass's debrief, then the input closed."""
        self._finish_pass()
        self.source.close()
