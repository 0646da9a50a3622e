"""A campaign's statistics from its table: outcome rates with exact (Clopper-Pearson) 95 % intervals,
the peak loads' quantiles and exceedance curves (the probability that a landing's peak exceeds x,
each point with its exact binomial 95 % interval), and the worst landings with their conditions."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

from .landing import OUTCOMES

CONFIDENCE = 0.95
# Peak loads with exceedance curves: over the traps, the tires (TIRES) over every landing whose main
# gears touched the deck.
LOADS = {
    "peak_hook_load_10hz_kN": "peak hook load, 10 Hz [kN]",
    "max_hook_stress_10hz_MPa": "peak hook stress (von Mises), 10 Hz [MPa]",
    "peak_nlg_kN": "peak nose-gear tire load [kN]",
    "peak_mlg_left_kN": "peak left main-gear tire load [kN]",
    "peak_mlg_right_kN": "peak right main-gear tire load [kN]",
    "stopping_distance_m": "stopping distance [m]",
    "peak_decel_mps2": "peak deceleration, 10 Hz [m/s^2]",
}
TIRES = ("peak_nlg_kN", "peak_mlg_left_kN", "peak_mlg_right_kN")
QUANTILES = (0.5, 0.9, 0.99)
WORST_KEY = "peak_hook_load_10hz_kN"


def rate(k: int, n: int) -> dict:
    """k of n, with the exact binomial interval."""
    if n == 0:
        return {"count": k, "of": n, "rate": None, "ci95": [None, None]}
    ci = stats.binomtest(k, n).proportion_ci(CONFIDENCE, method="exact")
    return {"count": int(k), "of": int(n), "rate": k / n, "ci95": [float(ci.low), float(ci.high)]}


def exceedance(values: np.ndarray) -> dict:
    """P(X > x) at each distinct value x, with the exact binomial interval of each point."""
    v = np.sort(values[np.isfinite(values)])
    n = v.size
    xs = np.unique(v)
    above = n - np.searchsorted(v, xs, side="right")
    lo, hi = [], []
    for k in above:
        ci = stats.binomtest(int(k), n).proportion_ci(CONFIDENCE, method="exact")
        lo.append(float(ci.low))
        hi.append(float(ci.high))
    return {"x": xs.tolist(), "p": (above / n).tolist(), "low": lo, "high": hi}


def _spread(values: np.ndarray, figures) -> dict:
    """figures(v) of the finite values v, as floats; None for each if there are none."""
    v = values[np.isfinite(values)]
    keys = figures(np.zeros(1))
    return {k: (float(x) if v.size else None) for k, x in (figures(v) if v.size else keys).items()}


def campaign_statistics(table: dict, worst: int = 10) -> dict:
    """The figures of a campaign table (execute.read_table)."""
    res, cond = table["results"], table["conditions"]
    n = len(res["outcome"])
    outcome = res["outcome"]
    counts = {name: int(np.sum(outcome == i)) for i, name in enumerate(OUTCOMES)}
    trapped = outcome == OUTCOMES.index("trap")
    wires = {int(w): int(np.sum(res["wire"][trapped] == w)) for w in np.unique(res["wire"][trapped])}
    loads = {}
    touched = np.isfinite(res["touchdown_sink_rate_mps"])
    for key, label in LOADS.items():
        over = touched if key in TIRES else trapped
        v = res[key][over & np.isfinite(res[key])]
        if v.size == 0:
            loads[key] = {"label": label, "n": 0}
            continue
        loads[key] = {"label": label, "n": int(v.size), "mean": float(v.mean()), "max": float(v.max()),
                      **{f"p{round(q * 100)}": float(np.quantile(v, q)) for q in QUANTILES},
                      "exceedance": exceedance(v)}
    order = [int(i) for i in np.argsort(-np.where(trapped, res[WORST_KEY], -np.inf), kind="stable") if trapped[i]]
    names = table["attrs"]["controllers"]

    def conditions(i):
        c = {k: float(v[i]) for k, v in cond.items() if k not in ("controller", "environment_seed") and math.isfinite(v[i])}
        c["controller"] = names[int(cond["controller"][i])]
        c["environment_seed"] = int(cond["environment_seed"][i])
        return c

    def results(i):
        return {k: (None if isinstance(v[i], float) and not math.isfinite(v[i]) else
                    OUTCOMES[int(v[i])] if k == "outcome" else v[i].item()) for k, v in res.items()}

    fired = res["envelope_frames_outside"] > 0
    return {
        "landings": n, "outcomes": counts,
        "boarding_rate": rate(int(trapped.sum()), n),
        "bolter_rate": rate(counts["bolter"] + counts["hook_skip"], n),
        "hook_skip_rate": rate(counts["hook_skip"], n),
        "ramp_strike_rate": rate(counts["ramp_strike"], n),
        "wires": wires,
        "failures": [{"index": int(i), "error": e} for i, e in sorted(table["attrs"]["errors"].items(), key=lambda x: int(x[0]))],
        "loads": loads,
        "worst": [{"index": i, "conditions": conditions(i), "results": results(i)} for i in order[:worst]],
        "rom_envelope": {"landings_monitor_fired": rate(int(fired.sum()), n),
                         "traps_monitor_fired": rate(int((fired & trapped).sum()), int(trapped.sum())),
                         "landings_conditions_outside": rate(int(np.sum(res["conditions_outside"] > 0)), n)},
        "ramp_clearance_m": _spread(res["ramp_clearance_m"], lambda v: {"min": v.min(), "p1": np.quantile(v, 0.01)}),
        "touchdown": {k: _spread(res[k], lambda v: {"mean": v.mean(), "std": v.std(), "max_abs": np.abs(v).max()})
                      for k in ("touchdown_sink_rate_mps", "touchdown_off_centre_m")},
    }
