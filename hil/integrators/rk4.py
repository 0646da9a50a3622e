"""Classic fixed-step fourth-order Runge-Kutta (compiled, allocation-free).

numba cannot cache a compiled function that passes another compiled function as a value, so the
scheme is split into its two kinds of arithmetic, and each model's stepper is the fixed sequence

    deriv(t, x, k1);            rk4_stage(x, k1, dt/2, xt)
    deriv(t + dt/2, xt, k2);    rk4_stage(x, k2, dt/2, xt)
    deriv(t + dt/2, xt, k3);    rk4_stage(x, k3, dt, xt)
    deriv(t + dt, xt, k4);      rk4_finish(x, k1, k2, k3, k4, dt)

with k1..k4 and xt preallocated arrays like x. Inputs are held over the step (zero-order hold).
"""

from numba import njit


@njit(cache=True, inline="always")
def rk4_stage(x, k, h, out):
    """out = x + h k."""
    for i in range(x.shape[0]):
        out[i] = x[i] + h * k[i]


@njit(cache=True, inline="always")
def rk4_finish(x, k1, k2, k3, k4, dt):
    """x += dt/6 (k1 + 2 k2 + 2 k3 + k4), in place."""
    for i in range(x.shape[0]):
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
