"""Benchmark: time per step of the cable model at about 100, 1 000 and 5 000 degrees of freedom,
side by side with OpenSeesPy on the identical model (anchors.md setup)."""

from __future__ import annotations

import numpy as np

from .reference_cases import Cable

SIZES = (32, 332, 1666)  # elements: 33, 333, 1667 nodes = 99, 999, 5001 dofs (fixed ends included)
DT_S, N_STEPS = 1e-4, 2000


def bench_fullorder(sizes=SIZES, n_steps: int = N_STEPS, progress=None) -> dict:
    cases = []
    for n_el in sizes:
        cable = Cable(n_el=n_el, load_N=200.0)
        ours, step_s, iters = cable.run(DT_S, n_steps)
        ref, os_iters = cable.run_opensees(DT_S, n_steps)
        os_step_s = min(cable.opensees_step_time(DT_S, n_steps) for _ in range(2))
        cases.append({
            "dofs": 3 * (n_el + 1),
            "step_ms": step_s * 1e3,
            "newton_iters": iters,
            "opensees_step_ms": os_step_s * 1e3,
            "opensees_newton_iters": os_iters,
            "speedup_vs_opensees": os_step_s / step_s,
            "max_diff_rel": float(np.abs(ours - ref).max() / cable.span_m),
        })
        if progress:
            progress(len(cases), len(sizes))
    dofs = np.log([c["dofs"] for c in cases])
    slope = float(np.polyfit(dofs, np.log([c["step_ms"] for c in cases]), 1)[0]) if len(cases) > 1 else None
    os_slope = float(np.polyfit(dofs, np.log([c["opensees_step_ms"] for c in cases]), 1)[0]) if len(cases) > 1 else None
    return {"benchmark": "fullorder", "dt_s": DT_S, "steps": n_steps, "cases": cases,
            "scaling_exponent": slope, "opensees_scaling_exponent": os_slope}
