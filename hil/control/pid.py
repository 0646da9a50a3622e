"""PID with a measured or filtered derivative and anti-windup by conditional integration (compiled).

Controllers are rows of two arrays: gains (n, 3) kp, ki, kd and states (n, N_PID_STATE) holding the
integral, the filtered error rate, the previous error and a started flag.
"""

from numba import njit

P_INT, P_RATE, P_PREV, P_STARTED = 0, 1, 2, 3
N_PID_STATE = 4


@njit(cache=True, inline="always")
def filtered_rate(states, k, error, dt, tf):
    """First-order filtered derivative of `error` (time constant tf) for controller k."""
    if states[k, P_STARTED] == 0.0:
        states[k, P_PREV] = error
        states[k, P_STARTED] = 1.0
    raw = (error - states[k, P_PREV]) / dt
    states[k, P_PREV] = error
    states[k, P_RATE] += dt / (tf + dt) * (raw - states[k, P_RATE])
    return states[k, P_RATE]


@njit(cache=True, inline="always")
def pid(gains, states, k, error, error_rate, dt, lo, hi):
    """kp e + ki int(e) + kd de/dt of controller k, clipped to [lo, hi]; the integral stops growing
    while the output is saturated in the direction of the error."""
    kp, ki, kd = gains[k, 0], gains[k, 1], gains[k, 2]
    u = kp * error + ki * states[k, P_INT] + kd * error_rate
    if (u < hi or error < 0.0) and (u > lo or error > 0.0):
        states[k, P_INT] += error * dt
        u = kp * error + ki * states[k, P_INT] + kd * error_rate
    return min(hi, max(lo, u))
