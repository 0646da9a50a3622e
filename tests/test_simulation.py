"""Steady-state stepping allocates nothing, and a FlightController driven from Python gives the same
flight as the compiled batch loop (the seam an external controller plugs into)."""

import numpy as np
from numba import njit
from numba.core.runtime import rtsys

from hil.config import load_config
from hil.control.reference_law import ReferenceLaw, law_step
from hil.scenario.build import build_approach
from hil.scenario.simulation import N_LOG, plant_step, run_batch

CFG = load_config()


@njit(cache=True)
def _steps(model, st, law, law_st, n):
    for _ in range(n):
        law_step(law, law_st, st.obs, model.dt, st.cmd)
        plant_step(model, st)


def _allocations(sim, n):
    before = rtsys.get_allocation_stats()
    _steps(sim.model, sim.state, sim.law, sim.law_state, n)
    after = rtsys.get_allocation_stats()
    return after.alloc - before.alloc, after.free - before.free


def test_no_heap_allocation_in_steady_state_stepping():
    """Crossing from Python into compiled code wraps each array argument once per call; the steps
    themselves must add nothing: 10 steps and 5000 steps cost the same allocations."""
    sim = build_approach(CFG)
    _steps(sim.model, sim.state, sim.law, sim.law_state, 100)  # compile and warm up
    per_call = _allocations(sim, 10)
    assert _allocations(sim, 5000) == per_call
    assert per_call[0] == per_call[1]  # and everything allocated is freed


def test_python_controller_loop_matches_batch_loop():
    n = 3000
    a = build_approach(CFG)
    log = np.zeros((n // a.model.log_stride + 2, N_LOG))
    run_batch(a.model, a.state, a.law, a.law_state, n, log)
    b = build_approach(CFG)
    controller = ReferenceLaw(b.law)
    controller.reset(b.state.obs)
    for _ in range(n):
        controller.update(b.state.obs, b.model.dt, b.state.cmd)
        plant_step(b.model, b.state)
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.state.cmd, b.state.cmd)
