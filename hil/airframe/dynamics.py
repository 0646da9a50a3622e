"""The airframe's equations of motion: aerodynamics + thrust + gravity + an external wrench (compiled).

The external wrench (body frame, about the CG) is the one seam through which the ground loads --
landing gear, hook and arresting gear -- reach the airframe (JSBSim's external reactions).
"""

from numba import njit

from ..frames import normalize_quat, quat_to_dcm, rotate_t
from ..integrators.rk4 import K1, K2, K3, K4, XT, rk4_finish, rk4_stage
from .aero import aero_wrench
from .rigid_body import GRAVITY_MPS2, QUAT, RATE, VEL, rigid_body_derivative

# Layout of the scratch buffer `buf` (float64, at least BUF_LEN).
B_WIND, B_VAIR, B_FORCE, B_MOMENT, B_COEF = 0, 3, 6, 9, 12
BUF_LEN = 18


@njit(cache=True)
def airframe_wrench(model, x, surfaces, thrust_N, wind_n, dcm, buf):
    """Aerodynamic + thrust force and moment (body, about the CG) into buf; returns (V, alpha, beta).

    dcm is filled with R(q) (body -> NED). wind_n: air velocity in NED [m/s].
    """
    quat_to_dcm(x[QUAT:QUAT + 4], dcm)
    wind_b = buf[B_WIND:B_WIND + 3]
    rotate_t(dcm, wind_n, wind_b)
    v_air = buf[B_VAIR:B_VAIR + 3]
    for i in range(3):
        v_air[i] = x[VEL + i] - wind_b[i]
    force = buf[B_FORCE:B_FORCE + 3]
    moment = buf[B_MOMENT:B_MOMENT + 3]
    speed, alpha, beta = aero_wrench(model.aero, model.density, v_air, x[RATE:RATE + 3], surfaces,
                                     buf[B_COEF:B_COEF + 6], force, moment)
    force[0] += thrust_N
    r = model.thrust_point  # moment of a thrust along body x: r x (T, 0, 0)
    moment[1] += r[2] * thrust_N
    moment[2] -= r[1] * thrust_N
    return speed, alpha, beta


@njit(cache=True)
def airframe_derivative(t, x, params, out):
    """dx/dt of the 13-state airframe. params = (model, surfaces (4) rad, thrust N, wind_n (3) m/s,
    external force (3) N body, external moment (3) N m body, dcm scratch (3, 3), buf scratch)."""
    model, surfaces, thrust, wind_n, f_ext, m_ext, dcm, buf = params
    airframe_wrench(model, x, surfaces, thrust, wind_n, dcm, buf)
    force = buf[B_FORCE:B_FORCE + 3]
    moment = buf[B_MOMENT:B_MOMENT + 3]
    for i in range(3):
        force[i] += f_ext[i]
        moment[i] += m_ext[i]
    rigid_body_derivative(x, force, moment, model.mass, model.inertia, model.inertia_inv,
                          GRAVITY_MPS2, dcm, out)


@njit(cache=True)
def airframe_rk4_step(t, x, dt, params, work):
    """One RK4 step of the airframe (inputs in params held), quaternion renormalised after it."""
    xt = work[XT]
    airframe_derivative(t, x, params, work[K1])
    rk4_stage(x, work[K1], 0.5 * dt, xt)
    airframe_derivative(t + 0.5 * dt, xt, params, work[K2])
    rk4_stage(x, work[K2], 0.5 * dt, xt)
    airframe_derivative(t + 0.5 * dt, xt, params, work[K3])
    rk4_stage(x, work[K3], dt, xt)
    airframe_derivative(t + dt, xt, params, work[K4])
    rk4_finish(x, work, dt)
    normalize_quat(x[QUAT:QUAT + 4])
