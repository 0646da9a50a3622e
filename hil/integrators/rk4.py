"""Classic fixed-step fourth-order Runge-Kutta (compiled, allocation-free).

numba cannot cache a compiled function that passes another compiled function as a value, so the
scheme is split into its two kinds of arithmetic, and each model's stepper is the fixed sequence

    deriv(t, x, k1);            rk4_stage(x, k1, dt/2, xt)
    deriv(t + dt/2, xt, k2);    rk4_stage(x, k2, dt/2, xt)
    deriv(t + dt/2, xt, k3);    rk4_stage(x, k3, dt, xt)
    deriv(t + dt, xt, k4);      rk4_finish(x, work, dt)

with work = (k1, k2, k3, k4, xt) a preallocated (5, n) array. Inputs are held over the step
(zero-order hold).
"""

from numba import njit

K1, K2, K3, K4, XT = 0, 1, 2, 3, 4


@njit(cache=True)
def rk4_stage(x, k, h, out):
    """out = x + h k."""
    for i in range(x.shape[0]):
        out[i] = x[i] + h * k[i]


@njit(cache=True)
def rk4_finish(x, work, dt):
    """x += dt/6 (k1 + 2 k2 + 2 k3 + k4), in place."""
    k1, k2, k3, k4 = work[K1], work[K2], work[K3], work[K4]
    for i in range(x.shape[0]):
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
