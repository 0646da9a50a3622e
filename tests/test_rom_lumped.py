"""The lumped arresting gear (rom/lumped/arresting_gear.py): momentum balance of its cables and
crosshead, quasi-static equilibrium with the engine and symmetry of a centred pull, no force
before the throat reaches the wire, and no allocation in steady-state stepping."""

import numpy as np
import pytest
from numba import njit
from numba.core.runtime import rtsys

from hil.config import load_config
from rom.lumped.arresting_gear import lumped_arrest_step, lumped_arresting_gear, new_lumped_state

WIRE_X_M = 67.0
FRAME_S = 1.0e-3


def _model():
    return lumped_arresting_gear(load_config().arresting_gear, WIRE_X_M)


def _throat_path(n: int, speed_mps: float, decel_mps2: float, y_m: float):
    """A throat that starts 1 m short of the wire on the pendant's line and slows uniformly to rest."""
    m = _model()
    t = np.arange(n) * FRAME_S
    v = np.maximum(speed_mps - decel_mps2 * t, 0.0)
    x = WIRE_X_M - 1.0 + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * FRAME_S)])
    pos = np.column_stack([x, np.full(n, y_m), np.full(n, m.sheaves[0, 2])])
    vel = np.column_stack([v, np.zeros(n), np.zeros(n)])
    return m, pos, vel


@njit
def _drive(m, st, pos, vel, dt, forces, momentum, impulse):
    for k in range(pos.shape[0]):
        lumped_arrest_step(m, st, pos[k], vel[k], dt, forces[k])
        p = m.crosshead_kg * st.crosshead[1]
        for s in range(2):
            for j in range(3):
                p += m.mass[j] * st.v[s, j]
        momentum[k] = p
        impulse[k] = dt * (st.tension[0] + st.tension[1] - st.engine_N[0])


def _run(m, pos, vel):
    n = pos.shape[0]
    st = new_lumped_state()
    forces, momentum, impulse = np.zeros((n, 3)), np.zeros(n), np.zeros(n)
    _drive(m, st, pos, vel, FRAME_S, forces, momentum, impulse)
    return st, forces, momentum, impulse


def test_the_cables_momentum_changes_by_the_impulse_of_throat_tension_less_engine_force():
    m, pos, vel = _throat_path(3000, 60.0, 25.0, 3.0)
    st, forces, momentum, impulse = _run(m, pos, vel)
    before = pos[:, 0] <= WIRE_X_M
    assert np.all(forces[before] == 0.0)
    assert st.crosshead[0] > 40.0  # a whole run-out
    # From the first frame well off the battery stop (which is the one external force besides the
    # throat and the engine) to the end.
    k1 = int(np.argmax(np.abs(momentum) > 1.0)) + 100
    gained = momentum[-1] - momentum[k1]
    assert gained == pytest.approx(impulse[k1 + 1:].sum(), rel=1e-9, abs=1e-6 * np.abs(impulse).sum())


def test_a_slow_centred_pull_is_symmetric_and_balances_the_engine():
    m, pos, vel = _throat_path(20000, 2.0, 0.0, 0.0)
    st, forces, _, _ = _run(m, pos, vel)
    assert st.tension[0] == pytest.approx(st.tension[1], rel=1e-12)
    assert abs(forces[-1, 1]) < 1e-6 * np.linalg.norm(forces[-1])
    # Quasi-static: the cables' pull on the crosshead equals the engine's force (inertia and the
    # dashpots' share well under a percent at 2 m/s).
    assert st.tension.sum() == pytest.approx(st.engine_N[0], rel=0.01)
    # The pull on the throat is the two tensions along the pendant's sides.
    d = m.sheaves - pos[-1]
    expect = sum(st.tension[s] * d[s] / np.linalg.norm(d[s]) for s in range(2))
    np.testing.assert_allclose(forces[-1], expect, rtol=1e-9)


def test_lumped_stepping_allocates_nothing_in_steady_state():
    def allocations(n):
        m, pos, vel = _throat_path(n, 60.0, 25.0, 2.0)
        st = new_lumped_state()
        out = (np.zeros((n, 3)), np.zeros(n), np.zeros(n))
        before = rtsys.get_allocation_stats()
        _drive(m, st, pos, vel, FRAME_S, *out)
        return rtsys.get_allocation_stats().alloc - before.alloc

    allocations(10)  # compile
    assert allocations(3000) == allocations(10)
