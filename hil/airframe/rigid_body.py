"""Rigid-body 6-DoF equations of motion (compiled).

State x (13): position NED [m] (0:3), velocity in body FRD [m/s] (3:6), attitude quaternion
body->NED, scalar first (6:10), body rates p, q, r [rad/s] (10:13). The force (excluding gravity)
and moment act in the body frame about the centre of gravity; gravity is added here.
"""

from numba import njit

from ..frames import quat_to_dcm

N_STATE = 13
POS, VEL, QUAT, RATE = 0, 3, 6, 10
GRAVITY_MPS2 = 9.80665


@njit(cache=True, inline="always")
def rigid_body_derivative(x, wrench, mass, inertia, inertia_inv, gravity, dcm, out):
    """Write dx/dt into `out`. wrench: (6,) force [N] then moment [N m], body frame, about the CG.
    dcm: 3x3 scratch, filled with R(q) (body -> NED) on return."""
    quat_to_dcm(x, QUAT, dcm)
    u, v, w = x[VEL], x[VEL + 1], x[VEL + 2]
    p, qr, r = x[RATE], x[RATE + 1], x[RATE + 2]
    # Position: earth-frame velocity.
    for i in range(3):
        out[POS + i] = dcm[i, 0] * u + dcm[i, 1] * v + dcm[i, 2] * w
    # Translational: F/m + g (body) - omega x v.
    gx, gy, gz = gravity * dcm[2, 0], gravity * dcm[2, 1], gravity * dcm[2, 2]
    out[VEL] = wrench[0] / mass + gx - (qr * w - r * v)
    out[VEL + 1] = wrench[1] / mass + gy - (r * u - p * w)
    out[VEL + 2] = wrench[2] / mass + gz - (p * v - qr * u)
    # Attitude: qdot = 0.5 q (x) (0, omega).
    q0, q1, q2, q3 = x[QUAT], x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]
    out[QUAT] = 0.5 * (-q1 * p - q2 * qr - q3 * r)
    out[QUAT + 1] = 0.5 * (q0 * p + q2 * r - q3 * qr)
    out[QUAT + 2] = 0.5 * (q0 * qr - q1 * r + q3 * p)
    out[QUAT + 3] = 0.5 * (q0 * r + q1 * qr - q2 * p)
    # Rotational: I omegadot = M - omega x (I omega).
    hx = inertia[0, 0] * p + inertia[0, 1] * qr + inertia[0, 2] * r
    hy = inertia[1, 0] * p + inertia[1, 1] * qr + inertia[1, 2] * r
    hz = inertia[2, 0] * p + inertia[2, 1] * qr + inertia[2, 2] * r
    mx = wrench[3] - (qr * hz - r * hy)
    my = wrench[4] - (r * hx - p * hz)
    mz = wrench[5] - (p * hy - qr * hx)
    for i in range(3):
        out[RATE + i] = inertia_inv[i, 0] * mx + inertia_inv[i, 1] * my + inertia_inv[i, 2] * mz
