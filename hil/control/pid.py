"""PID with a measured or filtered derivative and anti-windup by conditional integration (compiled).

State per controller (N_PID_STATE,): integral, filtered error rate, previous error, started flag.
"""

from numba import njit

P_INT, P_RATE, P_PREV, P_STARTED = 0, 1, 2, 3
N_PID_STATE = 4


@njit(cache=True)
def filtered_rate(st, error, dt, tf):
    """First-order filtered derivative of `error` (time constant tf), kept in the state."""
    if st[P_STARTED] == 0.0:
        st[P_PREV] = error
        st[P_STARTED] = 1.0
    raw = (error - st[P_PREV]) / dt
    st[P_PREV] = error
    st[P_RATE] += dt / (tf + dt) * (raw - st[P_RATE])
    return st[P_RATE]


@njit(cache=True)
def pid(gains, st, error, error_rate, dt, lo, hi):
    """kp e + ki int(e) + kd de/dt, clipped to [lo, hi]; the integral stops growing while the output
    is saturated in the direction of the error."""
    kp, ki, kd = gains[0], gains[1], gains[2]
    u = kp * error + ki * st[P_INT] + kd * error_rate
    if (u < hi or error < 0.0) and (u > lo or error > 0.0):
        st[P_INT] += error * dt
        u = kp * error + ki * st[P_INT] + kd * error_rate
    return min(hi, max(lo, u))
