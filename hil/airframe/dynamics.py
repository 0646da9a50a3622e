"""The airframe's equations of motion: aerodynamics + thrust + gravity + an external wrench (compiled).

The external wrench (body frame, about the CG) is the one seam through which the ground loads --
landing gear, hook and arresting gear -- reach the airframe (JSBSim's external reactions).
"""

from numba import njit

from ..frames import normalize_quat, quat_to_dcm
from ..integrators.rk4 import rk4_finish, rk4_stage
from .aero import aero_wrench
from .rigid_body import GRAVITY_MPS2, QUAT, RATE, VEL, rigid_body_derivative


@njit(cache=True, inline="always")
def airframe_wrench(model, x, surfaces, thrust_N, wind_n, dcm, coef, wrench):
    """Aerodynamic + thrust force and moment (body, about the CG) into wrench (6); returns
    (airspeed, alpha, beta). dcm is filled with R(q) (body -> NED); wind_n: air velocity NED [m/s]."""
    quat_to_dcm(x, QUAT, dcm)
    ua = x[VEL] - (dcm[0, 0] * wind_n[0] + dcm[1, 0] * wind_n[1] + dcm[2, 0] * wind_n[2])
    va = x[VEL + 1] - (dcm[0, 1] * wind_n[0] + dcm[1, 1] * wind_n[1] + dcm[2, 1] * wind_n[2])
    wa = x[VEL + 2] - (dcm[0, 2] * wind_n[0] + dcm[1, 2] * wind_n[1] + dcm[2, 2] * wind_n[2])
    speed, alpha, beta = aero_wrench(model.aero, model.density, ua, va, wa, x[RATE], x[RATE + 1],
                                     x[RATE + 2], surfaces, coef, wrench)
    a = model.aero_reference  # the aero moment moved from the tables' reference point to the CG: a x F
    fx, fy, fz = wrench[0], wrench[1], wrench[2]
    wrench[3] += a[1] * fz - a[2] * fy
    wrench[4] += a[2] * fx - a[0] * fz
    wrench[5] += a[0] * fy - a[1] * fx
    r = model.thrust_point  # thrust along body x at r: moment r x (T, 0, 0)
    wrench[0] += thrust_N
    wrench[4] += r[2] * thrust_N
    wrench[5] -= r[1] * thrust_N
    return speed, alpha, beta


@njit(cache=True, inline="always")
def airframe_derivative(t, x, params, out):
    """dx/dt of the 13-state airframe. params = (model, surfaces (4) rad, thrust N, wind_n (3) m/s,
    external wrench (6) body N and N m, dcm scratch (3, 3), coef scratch (6), wrench scratch (6))."""
    model, surfaces, thrust, wind_n, ext, dcm, coef, wrench = params
    airframe_wrench(model, x, surfaces, thrust, wind_n, dcm, coef, wrench)
    for i in range(6):
        wrench[i] += ext[i]
    rigid_body_derivative(x, wrench, model.mass, model.inertia, model.inertia_inv, GRAVITY_MPS2, dcm, out)


@njit(cache=True, inline="always")
def airframe_rk4_step(t, x, dt, params, work):
    """One RK4 step of the airframe (inputs in params held), quaternion renormalised after it.
    work: tuple (k1, k2, k3, k4, xt) of arrays like x."""
    k1, k2, k3, k4, xt = work
    airframe_derivative(t, x, params, k1)
    rk4_stage(x, k1, 0.5 * dt, xt)
    airframe_derivative(t + 0.5 * dt, xt, params, k2)
    rk4_stage(x, k2, 0.5 * dt, xt)
    airframe_derivative(t + 0.5 * dt, xt, params, k3)
    rk4_stage(x, k3, dt, xt)
    airframe_derivative(t + dt, xt, params, k4)
    rk4_finish(x, k1, k2, k3, k4, dt)
    normalize_quat(x, QUAT)
