"""Torque-free rigid body: kinetic energy and angular momentum are conserved, the quaternion stays unit."""

import numpy as np
from numba import njit

from hil.airframe.rigid_body import N_STATE, QUAT, RATE, rigid_body_derivative
from hil.frames import euler_to_quat_py, normalize_quat, quat_to_dcm
from hil.integrators.rk4 import rk4_finish, rk4_stage

# Paper Table 2 inertia with a product of inertia, so that all three axes couple.
INERTIA = np.array([[30898.0, 0.0, -2000.0], [0.0, 239720.0, 0.0], [-2000.0, 0.0, 259970.0]])


@njit(cache=True)
def _free(t, x, params, out):
    inertia, inv, wrench, dcm = params
    rigid_body_derivative(x, wrench, 14000.0, inertia, inv, 0.0, dcm, out)


@njit(cache=True)
def _run(x, dt, n, params, renormalise, history):
    k1, k2, k3, k4, xt = np.zeros(13), np.zeros(13), np.zeros(13), np.zeros(13), np.zeros(13)
    for i in range(n):
        _free(0.0, x, params, k1)
        rk4_stage(x, k1, 0.5 * dt, xt)
        _free(0.0, xt, params, k2)
        rk4_stage(x, k2, 0.5 * dt, xt)
        _free(0.0, xt, params, k3)
        rk4_stage(x, k3, dt, xt)
        _free(0.0, xt, params, k4)
        rk4_finish(x, k1, k2, k3, k4, dt)
        if renormalise:
            normalize_quat(x, QUAT)
        history[i] = x


def _invariants(x):
    w = x[RATE:RATE + 3]
    dcm = np.zeros((3, 3))
    quat_to_dcm(x, QUAT, dcm)
    return 0.5 * w @ INERTIA @ w, dcm @ (INERTIA @ w)


def test_torque_free_body_conserves_energy_and_momentum():
    x = np.zeros(N_STATE)
    x[QUAT:QUAT + 4] = euler_to_quat_py(0.3, -0.2, 1.0)
    x[RATE:RATE + 3] = [0.05, 1.0, 0.05]  # near the intermediate (pitch) axis: a tumble
    params = (INERTIA, np.linalg.inv(INERTIA), np.zeros(6), np.zeros((3, 3)))
    n = 20000
    history = np.zeros((n, N_STATE))
    e0, h0 = _invariants(x)
    _run(x, 1e-3, n, params, False, history)  # 20 s, no renormalisation: the integrator alone
    for row in history[::500]:
        e, h = _invariants(row)
        assert abs(e - e0) / e0 < 1e-8
        assert np.linalg.norm(h - h0) / np.linalg.norm(h0) < 1e-8
        assert abs(np.linalg.norm(row[QUAT:QUAT + 4]) - 1.0) < 1e-10
    assert np.ptp(history[:, RATE + 1]) > 1.0  # it really tumbles: the pitch rate reverses


def test_free_fall_and_constant_velocity():
    """With gravity and no force: the body falls at g with its velocity in the body frame rotated."""
    x = np.zeros(N_STATE)
    x[QUAT:QUAT + 4] = euler_to_quat_py(0.0, 0.0, 0.5)
    x[3] = 10.0  # 10 m/s along body x, heading 0.5 rad
    out, dcm = np.zeros(N_STATE), np.zeros((3, 3))
    rigid_body_derivative(x, np.zeros(6), 1.0, np.eye(3), np.eye(3), 9.80665, dcm, out)
    np.testing.assert_allclose(out[:3], [10 * np.cos(0.5), 10 * np.sin(0.5), 0.0], atol=1e-12)
    np.testing.assert_allclose(dcm @ out[3:6], [0.0, 0.0, 9.80665], atol=1e-12)
