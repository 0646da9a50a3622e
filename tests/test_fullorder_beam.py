"""3D corotational beam against Euler-Bernoulli: tip deflection and stress, first natural frequency,
a tip moment that rolls the cantilever into a half circle (large rotation), and the internal force
as the gradient of the strain energy."""

import math

import numpy as np
import pytest

from fullorder.assembly import assemble
from fullorder.integrators.generalized_alpha import static
from fullorder.model import ModelBuilder, new_state
from fullorder.solver import Solver

E, G, RHO = 2.0e11, 8.0e10, 7850.0
WIDTH, DEPTH = 0.05, 0.1                      # section: width along y, depth along z
AREA = WIDTH * DEPTH
I_Z, I_Y = DEPTH * WIDTH ** 3 / 12, WIDTH * DEPTH ** 3 / 12
J = 0.229 * DEPTH * WIDTH ** 3                # rectangle 2:1 (Roark)
LENGTH, N_EL = 2.0, 10


def _cantilever(tip_load=None, tip_moment=None, ramp_s=1.0):
    b = ModelBuilder()
    nodes = [b.add_node([LENGTH * k / N_EL, 0.0, 0.0], ndof=6) for k in range(N_EL + 1)]
    for i, j in zip(nodes[:-1], nodes[1:]):
        # Local axis 2 along z: i2 about z, i3 about local 3 (= -y); c2 along z, c3 along y.
        b.add_beam(i, j, E, G, AREA, I_Z, I_Y, J, DEPTH / 2, WIDTH / 2, axis2=(0, 0, 1), mass_per_length=RHO * AREA)
    b.fix(nodes[0], range(6))
    if tip_load is not None:
        b.load(nodes[-1], 2, [0.0, ramp_s], [tip_load, tip_load])
    if tip_moment is not None:
        b.load(nodes[-1], 4, [0.0, ramp_s], [0.0, tip_moment])
    return b.build(), nodes


def test_cantilever_tip_deflection_and_stress():
    load = 100.0
    model, nodes = _cantilever(tip_load=load)
    st = new_state(model)
    s = Solver(model, 1.0, static())
    s.start(st)
    s.step(st)
    tip = st.u[model.dof[nodes[-1], 2]]
    assert tip == pytest.approx(load * LENGTH ** 3 / (3 * E * I_Y), rel=1e-3)
    assert st.beam_stress[0] == pytest.approx(load * LENGTH * (DEPTH / 2) / I_Y, rel=1e-3)  # root fibre


def test_cantilever_first_natural_frequency():
    load = 1000.0
    model, nodes = _cantilever(tip_load=load)
    st = new_state(model)
    s = Solver(model, 1.0, static())
    s.start(st)
    s.step(st)
    free, _ = _cantilever()
    st2 = new_state(free)
    st2.u[:], st2.rot[:] = st.u, st.rot    # release from the statically deflected shape
    dt = 2e-4
    s2 = Solver(free, dt)
    s2.start(st2)
    h, _, iters = s2.run(st2, 1000, record_dofs=[free.dof[nodes[-1], 2]])
    y, t = h[:, 0], dt * np.arange(h.shape[0])
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = t[up] - y[up] * dt / (y[up + 1] - y[up])
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    f1 = 1.8751 ** 2 / (2 * math.pi) * math.sqrt(E * I_Y / (RHO * AREA * LENGTH ** 4))
    assert 1.0 / period == pytest.approx(f1, rel=0.01)
    assert iters[1:].mean() <= 3.0  # Newton converges quadratically on the tangent


def test_tip_moment_rolls_the_cantilever_into_a_half_circle():
    """M = pi EI / L bends the beam into a half circle of radius L / pi: the tip comes back over the
    root at height 2 L / pi, pointing backwards."""
    moment = math.pi * E * I_Y / LENGTH
    model, nodes = _cantilever(tip_moment=-moment)  # about -y: the beam curls toward -z
    st = new_state(model)
    s = Solver(model, 0.05, static())
    s.start(st)
    s.run(st, 20)
    tip = model.x0[nodes[-1]] + st.u[model.dof[nodes[-1], :3]]
    assert abs(tip[0]) < 0.01 * LENGTH
    assert abs(abs(tip[2]) - 2 * LENGTH / math.pi) < 0.01 * LENGTH
    axis = st.rot[nodes[-1]] @ np.array([1.0, 0.0, 0.0])
    assert axis[0] == pytest.approx(-1.0, abs=0.01)  # the tip's tangent has turned through 180 degrees


def test_beam_force_is_the_gradient_of_its_strain_energy():
    model, nodes = _cantilever()
    st = new_state(model)
    rng = np.random.default_rng(3)
    st.u[:] = rng.normal(0.0, 0.01, model.n_dof)
    st.rot[:] = np.eye(3)

    def energy_and_force(u):
        f = np.zeros(model.n_dof)
        e, _, _ = assemble(model, st, u, st.v, f, st.matrix, 0.0, 0.0)
        return e, f

    _, force = energy_and_force(st.u)
    h = 1e-6
    for d in rng.choice(model.free, 12, replace=False):
        up, down = st.u.copy(), st.u.copy()
        up[d] += h
        down[d] -= h
        grad = (energy_and_force(up)[0] - energy_and_force(down)[0]) / (2 * h)
        assert grad == pytest.approx(force[d], rel=1e-4, abs=1e-6 * np.abs(force).max())
