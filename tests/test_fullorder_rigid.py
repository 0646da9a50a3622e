"""Rigid bodies and joints: torque-free motion against the airframe's RK4 rigid body, a compound
pendulum on a spherical joint, and a revolute joint that frees one rotation only."""

import math

import numpy as np
import pytest

from fullorder.model import E_KINETIC, E_STRAIN, ModelBuilder, new_state
from fullorder.solver import Solver
from hil.airframe.rigid_body import N_STATE, QUAT, RATE, rigid_body_derivative
from hil.frames import euler_to_quat_py, quat_to_dcm

INERTIA = np.diag([30898.0, 239720.0, 259970.0])  # the paper's airframe (Table 2)


def _rk4_reference(omega_body0, t_end, dt):
    """Torque-free rigid body by RK4 (hil): spatial angular velocity over time."""
    x = np.zeros(N_STATE)
    x[QUAT:QUAT + 4] = euler_to_quat_py(0.0, 0.0, 0.0)
    x[RATE:RATE + 3] = omega_body0
    out, dcm = np.zeros(N_STATE), np.zeros((3, 3))
    inv = np.linalg.inv(INERTIA)

    def deriv(y):
        rigid_body_derivative(y, np.zeros(6), 1.0, INERTIA, inv, 0.0, dcm, out)
        return out.copy()

    spatial = []
    for _ in range(round(t_end / dt)):
        k1 = deriv(x)
        k2 = deriv(x + 0.5 * dt * k1)
        k3 = deriv(x + 0.5 * dt * k2)
        k4 = deriv(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x[QUAT:QUAT + 4] /= np.linalg.norm(x[QUAT:QUAT + 4])
        quat_to_dcm(x, QUAT, dcm)
        spatial.append(dcm @ x[RATE:RATE + 3])
    return np.array(spatial)


def test_torque_free_body_matches_rk4_and_conserves_energy_and_momentum():
    omega0 = np.array([0.3, 1.0, 0.3])  # about the intermediate axis, perturbed: it tumbles
    b = ModelBuilder()
    n = b.add_node([0.0, 0.0, 0.0], ndof=6)
    b.add_rigid_body(n, 14000.0, INERTIA)
    model = b.build()
    st = new_state(model)
    st.v[model.dof[n, 3:6]] = omega0
    dt, t_end = 1e-3, 6.0
    s = Solver(model, dt)
    s.start(st)
    h, e, _ = s.run(st, round(t_end / dt))
    ref = _rk4_reference(omega0, t_end, 1e-3)
    omega = np.zeros((len(ref), 3))
    # Re-run recording the spatial angular velocity (the rotation dofs' velocities).
    st = new_state(model)
    st.v[model.dof[n, 3:6]] = omega0
    s.start(st)
    for k in range(len(ref)):
        s.step(st)
        omega[k] = st.v[model.dof[n, 3:6]]
    assert np.ptp(ref[:, 0]) > 0.5                           # the tumble is real
    assert np.max(np.abs(omega - ref)) < 2e-3 * np.linalg.norm(omega0)
    ke = e[:, E_KINETIC]
    assert np.ptp(ke) / ke[0] < 1e-3
    h0 = INERTIA @ omega0
    q = st.rot[n]
    h_end = q @ INERTIA @ q.T @ omega[-1]
    assert np.linalg.norm(h_end - h0) / np.linalg.norm(h0) < 2e-3


def test_compound_pendulum_on_a_spherical_joint():
    """A 100 kg bar-like body hanging 1 m below a fixed point: small swings at 2 pi sqrt(I_o/(m g d))."""
    g, m, d = 9.80665, 100.0, 1.0
    i_cg = np.diag([10.0, 10.0, 1.0])
    b = ModelBuilder(gravity=(0.0, 0.0, g))
    body = b.add_node([0.0, 0.0, d], ndof=6)   # centre of mass 1 m below the pivot (z down)
    pivot = b.add_node([0.0, 0.0, 0.0])
    b.fix(pivot)
    b.add_rigid_body(body, m, i_cg)
    b.add_joint(body, pivot, stiffness=1e9, damping=1e4)
    model = b.build()
    st = new_state(model)
    st.v[model.dof[body, 4]] = 0.1            # a small swing about y
    st.v[model.dof[body, 0]] = 0.1 * d        # with the matching velocity of the centre of mass
    dt = 1e-3
    s = Solver(model, dt)
    s.start(st)
    h, _, _ = s.run(st, 6000, record_dofs=[model.dof[body, 0]])
    x, t = h[:, 0], dt * np.arange(h.shape[0])
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    tc = t[up] - x[up] * dt / (x[up + 1] - x[up])
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    expected = 2 * math.pi * math.sqrt((i_cg[1, 1] + m * d * d) / (m * g * d))
    assert period == pytest.approx(expected, rel=0.01)


def test_revolute_joint_frees_one_rotation_only():
    """A body hinged about y to a fixed 6-dof node: spun about y and x at once, it keeps the spin about
    the hinge and the joint stops the rotation about x."""
    b = ModelBuilder()
    body = b.add_node([0.0, 0.0, 0.0], ndof=6)
    hinge = b.add_node([0.0, 0.0, 0.0], ndof=6)
    b.fix(hinge, range(6))
    b.add_rigid_body(body, 50.0, np.diag([2.0, 3.0, 4.0]))
    b.add_joint(body, hinge, stiffness=1e8, damping=1e3, axis=(0.0, 1.0, 0.0), axis_stiffness=1e7)
    model = b.build()
    st = new_state(model)
    st.v[model.dof[body, 3]] = 0.5  # about x: blocked
    st.v[model.dof[body, 4]] = 2.0  # about y: free
    s = Solver(model, 1e-3)
    s.start(st)
    s.run(st, 2000)
    axis = st.rot[body] @ np.array([0.0, 1.0, 0.0])
    assert abs(axis[1]) > 0.999                                  # the hinge axis stays put
    assert st.v[model.dof[body, 4]] == pytest.approx(2.0, rel=0.02)  # the free spin carries on
    angle_y = math.atan2(st.rot[body][0, 2], st.rot[body][0, 0])
    assert abs(angle_y) > 0.5                                    # and the body really turned about y
