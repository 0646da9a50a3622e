"""Engine thrust with a first-order spool lag, and control-surface actuators (compiled).

Both are advanced once per physics step by their exact discrete update and held constant over the
RK4 step (zero-order hold).
"""

import math

from numba import njit


@njit(cache=True, inline="always")
def spool(thrust_N, throttle, thrust_mil_N, time_constant_s, dt):
    """Thrust after dt: first-order lag toward throttle x military thrust."""
    target = throttle * thrust_mil_N
    return target + (thrust_N - target) * math.exp(-dt / time_constant_s)


@njit(cache=True, inline="always")
def actuate(position, command, lo, hi, rate_max, time_constant_s, dt):
    """Surface position after dt: first-order servo toward the command, rate- and travel-limited."""
    cmd = min(hi, max(lo, command))
    step = (cmd - position) * (1.0 - math.exp(-dt / time_constant_s))
    limit = rate_max * dt
    step = min(limit, max(-limit, step))
    return min(hi, max(lo, position + step))
