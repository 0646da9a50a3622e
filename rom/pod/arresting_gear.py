"""The POD-ECSW wire ROM (rom/pod/wire.py) as the ground ROMs' arresting gear: the online half that
rom/runtime.py steps in place of the lumped arresting gear, through the same two calls (engage,
step: rom.runtime's arresting-gear seam).

At engagement the reduced wire starts from rest (q = 0: the gear as built), its throat a frame
before the hook's throat, relative to the caught wire (the one wire model at wire 1 serves every
wire). Each 1 ms frame is SUBSTEPS Newmark-Newton steps (rom/pod/reduced.py, the full-order
tolerances and step cuts) with the throat moved linearly from where the reduced wire has it to the
hook's throat at the frame's end (its position plus its velocity times the frame), at the hook's
throat's velocity: Newmark's velocity from the displacements alone rings, undamped, about a path
that turns at every frame, and the throat's contact damping pulled with that ringing (frames of
nothing and of several hundred kN in turn). The pull on the throat is the mean of the steps'
interface forces. The throat's position and velocity relative to the wire are checked against the
range of the training paths (the envelope): a step outside counts.

Frame: the landing-area frame (x along the landing axis, y to starboard, z down).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fullorder.arrest import WireModel

from .reduced import ReducedModel, ReducedState, initialize_reduced, new_reduced_state, reduced_advance
from .wire import SAMPLED_SETS, WireRom, wire_model, wire_reduced_model

SUBSTEPS = 5               # reduced steps per 1 ms frame: 0.2 ms, the step the wire ROM is trained and checked at
NEWMARK = (0.25, 0.5)      # beta, gamma: the full-order Newmark's
TOL_Q, TOL_R = 1e-8, 1e-6  # the full-order solver's tolerances
MAX_ITER, MAX_CUTS = 25, 6
THROAT_FEATURES = ("x_from_wire_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps")
# An artifact's arrays (rom/artifact.py, component "arresting_gear"): the basis on the wire model's
# dofs, each sampled set's elements and ECSW weights, and the training paths' envelope.
POD_ARRAYS = ("basis", *(f"{s}_{k}" for s in SAMPLED_SETS for k in ("elements", "weights")), "x_min", "x_max")


class PodArrestingGear(NamedTuple):
    """Frozen: the reduced wire, its throat's place, and what the diagnostics read."""
    reduced: ReducedModel
    sheave_z_m: float            # the pendant's height, frame z (negative: above the deck)
    wire_x_m: float              # the wire model's wire (wire 1) [m]
    throat_start_m: np.ndarray   # (3,) the wire model's throat reference position, frame
    pres_axis: np.ndarray        # (3,) int: the frame axis of each prescribed dof (model.pres_dofs order)
    crosshead_row: np.ndarray    # (r,) basis row of the crosshead's x dof (payout = -u)
    crosshead_ref_m: float       # u_ref there
    pendant_x0: np.ndarray       # (n_p, 3) m, the pendant nodes as built, port to starboard
    pendant_basis: np.ndarray    # (n_p, 3, r) their basis rows
    pendant_ref: np.ndarray      # (n_p, 3) their u_ref
    pendant_ea: np.ndarray       # (n_p - 1,) N, the pendant bars
    pendant_rest_m: np.ndarray   # (n_p - 1,)
    sheave_cables: np.ndarray    # (2,) int: port, starboard sheave cables in the sampled mesh
    throat_lo: np.ndarray        # (6,) THROAT_FEATURES: the envelope of the training paths
    throat_hi: np.ndarray
    substep_s: float
    sampled: tuple               # per SAMPLED_SETS (elements, weights): what a case's gear is rebuilt with


class PodArrestState(NamedTuple):
    """Mutable, preallocated."""
    reduced: ReducedState
    wire_x: np.ndarray       # (1,) m: the wire caught; nan before engagement
    tension: np.ndarray      # (2,) N: the pendant's tension 3.5 m either side of the throat (as the full-order log's)
    purchase: np.ndarray     # (2,) N: the sheave cables' tension
    crosshead: np.ndarray    # (2,) payout [m], rate [m/s]
    work: np.ndarray         # (3, 3) scratch: the frame's first and last throat displacements (pres_dofs order), a force
    features: np.ndarray     # (6,) THROAT_FEATURES at the last frame's end
    outside: np.ndarray      # (1,) int: frames with a feature outside the envelope
    first_outside: np.ndarray  # (2,) first such frame's time from engagement [s] and feature (-1 none)
    failed: np.ndarray       # (1,) int: frames whose Newton failed at every step cut (held at their start)


def pod_components(rom: WireRom, throat_lo, throat_hi) -> dict:
    """A trained wire ROM and its training paths' envelope as an artifact's arrays (POD_ARRAYS)."""
    out = {"basis": rom.reduced.basis, "x_min": np.asarray(throat_lo, float), "x_max": np.asarray(throat_hi, float)}
    for name in SAMPLED_SETS:
        out[f"{name}_elements"] = np.asarray(rom.sampled[name][0], np.int64)
        out[f"{name}_weights"] = np.asarray(rom.sampled[name][1], float)
    return out


def pod_arresting_gear_from_arrays(arrays: dict, setup, margin: float) -> PodArrestingGear:
    """The online wire ROM of an artifact's arrays (POD_ARRAYS) on the wire model of an arrest setup
    (fullorder.arrest.ArrestSetup: its engine setting), the envelope widened by margin of its range.
    ValueError when the arrays do not fit the setup's wire model."""
    wm = wire_model(setup)
    basis = np.asarray(arrays["basis"], float)
    if basis.ndim != 2 or basis.shape[0] != wm.model.n_dof:
        raise ValueError(f"the basis is {basis.shape}; this configuration's wire model has {wm.model.n_dof} dofs "
                         "(the ROM was trained on another arresting gear or pendant mesh)")
    sampled = {}
    for name in SAMPLED_SETS:
        e, w = np.asarray(arrays[f"{name}_elements"], np.int64), np.asarray(arrays[f"{name}_weights"], float)
        n = getattr(wm.model, name).nodes.shape[0]
        if e.shape != w.shape or e.size == 0 or e.min() < 0 or e.max() >= n:
            raise ValueError(f"{name}_elements must index the wire model's {n} {name}, one weight each")
        sampled[name] = (e, w)
    lo, hi = np.asarray(arrays["x_min"], float), np.asarray(arrays["x_max"], float)
    if lo.shape != (len(THROAT_FEATURES),) or hi.shape != lo.shape:
        raise ValueError(f"x_min and x_max must hold the {len(THROAT_FEATURES)} throat features {THROAT_FEATURES}")
    pad = margin * (hi - lo)
    return pod_arresting_gear(wm, wire_reduced_model(wm, basis, sampled), setup.arresting_gear, lo - pad, hi + pad,
                              tuple(sampled[n] for n in SAMPLED_SETS))


def pod_arresting_gear(wm: WireModel, reduced: ReducedModel, gear: dict, throat_lo, throat_hi, sampled: tuple,
                       substep_s: float = 1.0e-3 / SUBSTEPS) -> PodArrestingGear:
    """The online wire ROM of the reduced model of wm (rom.pod.reduced.reduced_model of wm.model;
    gear: its arresting_gear.toml configuration), with the training paths' envelope throat_lo,
    throat_hi (6,) in THROAT_FEATURES; sampled: its ECSW sets, kept for rebuilding."""
    m = wm.model
    axis = np.array([int(np.argwhere(m.dof[wm.throat, :3] == d)[0, 0]) for d in m.pres_dofs], np.int64)
    pend = np.asarray(wm.wire.pendant, np.int64)
    dofs = m.dof[pend, :3]
    bars = np.asarray(wm.wire.pendant_bars, np.int64)
    cx = m.dof[wm.wire.crosshead, 0]
    phi = reduced.basis
    return PodArrestingGear(
        reduced, -float(gear["pendant"]["height_m"]),
        float(wm.wire.x_wire_m), np.asarray(wm.throat_start_m, float), axis,
        np.ascontiguousarray(phi[cx]), float(reduced.u_ref[cx]), np.ascontiguousarray(m.x0[pend], float),
        np.ascontiguousarray(phi[dofs]), np.ascontiguousarray(reduced.u_ref[dofs]),
        np.ascontiguousarray(m.bars.ea[bars]), np.ascontiguousarray(m.bars.rest_length[bars]),
        np.asarray(wm.wire.sheave_cables, np.int64), np.asarray(throat_lo, float), np.asarray(throat_hi, float),
        float(substep_s), tuple(sampled))


def new_pod_state(m: PodArrestingGear) -> PodArrestState:
    return PodArrestState(new_reduced_state(m.reduced), np.full(1, np.nan), np.zeros(2), np.zeros(2), np.zeros(2),
                          np.zeros((3, 3)), np.zeros(6), np.zeros(1, np.int64), np.array([np.nan, -1.0]),
                          np.zeros(1, np.int64))


@njit(cache=True, inline="always")
def _throat_displacement(m, wire_x_m, pos, out):
    """The wire model's throat displacements (pres_dofs order) for the throat at pos (3,) [m, frame]
    on the wire at wire_x_m."""
    for k in range(3):
        a = m.pres_axis[k]
        p = pos[a] - wire_x_m + m.wire_x_m if a == 0 else pos[a]
        out[k] = p - m.throat_start_m[a]


@njit(cache=True)
def _advance(m, st, n, h, vel, force_out):
    """n reduced steps of h [s], the throat moved linearly from st.work[0] to st.work[1]
    (displacements, pres_dofs order) at vel (3,) [m/s, frame]; force_out (3,) = the pull's mean over
    them [N, frame]. A frame whose Newton fails at every step cut stops there (st.failed counts it)."""
    rs, rm = st.reduced, m.reduced
    start, end = st.work[0], st.work[1]
    for i in range(3):
        force_out[i] = 0.0
        rs.pres_target_v[i] = vel[m.pres_axis[i]]
    for k in range(1, n + 1):
        for i in range(3):
            rs.pres_target[i] = start[i] + (end[i] - start[i]) * k / n
        if not reduced_advance(rm, rs, h, NEWMARK[0], NEWMARK[1], TOL_Q, TOL_R, MAX_ITER, MAX_CUTS):
            st.failed[0] += 1
            return
        for i in range(3):
            force_out[m.pres_axis[i]] += rs.interface_force[i] / n


@njit(cache=True)
def pod_engage(m, st, wire_x_m, throat):
    """The wire at wire_x_m [m] caught with the throat at throat (6,) [m, m/s, frame]: the reduced
    wire from rest with its throat a frame back along the throat's velocity, stepped a frame to the
    throat (the crossing: the capture), so that the next step goes on at the throat's velocity."""
    rs = st.reduced
    st.wire_x[0] = wire_x_m
    rs.t[0] = 0.0
    rs.q[:] = 0.0
    rs.qd[:] = 0.0
    rs.f_user_r[:] = 0.0
    rs.work.segment_capture_t[:] = -1.0
    frame = m.substep_s * SUBSTEPS
    back = st.work[1]  # the throat a frame back (work[1] then holds the frame's end)
    for i in range(3):
        back[i] = throat[i] - frame * throat[3 + i]
    _throat_displacement(m, wire_x_m, back, rs.pres_u)
    for k in range(3):
        rs.pres_v[k] = throat[3 + m.pres_axis[k]]
    initialize_reduced(m.reduced, rs)
    st.outside[0] = 0
    st.first_outside[0], st.first_outside[1] = np.nan, -1.0
    st.failed[0] = 0
    st.work[0, :] = rs.pres_u
    _throat_displacement(m, wire_x_m, throat, st.work[1])
    _advance(m, st, SUBSTEPS, m.substep_s, throat[3:], st.work[2])


@njit(cache=True)
def _diagnostics(m, st, throat_y):
    """Tensions, purchase and payout after a frame, from the reduced state."""
    rs, w = st.reduced, st.reduced.work
    q, qd = rs.q, rs.qd
    u = m.crosshead_ref_m
    v = 0.0
    for a in range(q.shape[0]):
        u += m.crosshead_row[a] * q[a]
        v += m.crosshead_row[a] * qd[a]
    st.crosshead[0], st.crosshead[1] = -u, -v
    st.purchase[0], st.purchase[1] = w.sheave_force[m.sheave_cables[0]], w.sheave_force[m.sheave_cables[1]]
    n = m.pendant_x0.shape[0]
    for side in range(2):
        y_at = throat_y + (7.0 * side - 3.5)
        best, k_best = math.inf, 0
        for k in range(n - 1):
            ym = 0.5 * (m.pendant_x0[k, 1] + m.pendant_x0[k + 1, 1])
            if abs(ym - y_at) < best:
                best, k_best = abs(ym - y_at), k
        ln2 = 0.0
        for c in range(3):
            pa, pb = m.pendant_x0[k_best, c] + m.pendant_ref[k_best, c], m.pendant_x0[k_best + 1, c] + m.pendant_ref[k_best + 1, c]
            for a in range(q.shape[0]):
                pa += m.pendant_basis[k_best, c, a] * q[a]
                pb += m.pendant_basis[k_best + 1, c, a] * q[a]
            ln2 += (pb - pa) * (pb - pa)
        rest = m.pendant_rest_m[k_best]
        st.tension[side] = max(0.0, m.pendant_ea[k_best] * (math.sqrt(ln2) - rest) / rest)


@njit(cache=True)
def pod_arrest_step(m, st, throat, throat_vel, dt, force_out):
    """Advance by dt [s] (a whole number of substeps) with the throat at throat (3,) [m] moving at
    throat_vel (3,) [m/s]; force_out (3,) = the pendant's pull on the throat [N, frame] (mean over
    the steps; zero before engagement)."""
    for i in range(3):
        force_out[i] = 0.0
    if math.isnan(st.wire_x[0]):
        return
    n = max(1, int(round(dt / m.substep_s)))
    start, end = st.work[0], st.work[1]
    for i in range(3):
        start[i] = throat[i] + dt * throat_vel[i]
    _throat_displacement(m, st.wire_x[0], start, end)
    start[:] = st.reduced.pres_u
    _advance(m, st, n, dt / n, throat_vel, force_out)
    _diagnostics(m, st, throat[1])
    f = st.features
    f[0], f[1], f[2] = throat[0] - st.wire_x[0], throat[1], throat[2]
    f[3], f[4], f[5] = throat_vel[0], throat_vel[1], throat_vel[2]
    for i in range(6):
        if f[i] < m.throat_lo[i] or f[i] > m.throat_hi[i]:
            st.outside[0] += 1
            if st.first_outside[1] < 0.0:
                st.first_outside[0], st.first_outside[1] = st.reduced.t[0], float(i)
            break


def pod_for_setup(m: PodArrestingGear, setup) -> PodArrestingGear:
    """m on the wire model of another arrest setup (a case's engine setting): the same basis,
    elements, weights and envelope."""
    wm = wire_model(setup)
    reduced = wire_reduced_model(wm, m.reduced.basis, dict(zip(SAMPLED_SETS, m.sampled)))
    return pod_arresting_gear(wm, reduced, setup.arresting_gear, m.throat_lo, m.throat_hi, m.sampled, m.substep_s)
