"""The ground-load ROMs at run time (torch-free, compiled, allocation-free): one frame of every
component together, from the airframe's state to the ground wrench on it.

`load_ground_rom(path)` reads an artifact into a frozen GroundRom (nets, geometry, envelope) and
`new_ground_state` preallocates its mutable state; `ground_frame(model, state, t, x, r)` is the
frame. Frame and state layout: rom/features.py. The wire ahead follows the full-order model's rule:
the one the throat (taken at the hook's deployed angle) has not passed by PASSED_WIRE_M; once the
throat is past it and the hook load passes ENGAGED_LOAD_N the wire is caught and stays. Further
ahead of the wire than any training run started, the distance to it is held at that farthest
distance: the hook and the wire cannot feel each other there, and the net is not asked to
extrapolate in a feature that does not matter.

Envelope monitor: a feature outside the range seen in training (widened by ENVELOPE_MARGIN of
that range) counts an out-of-envelope frame for its component; the first one's time and feature are
kept, so the run can say where it extrapolated.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .artifact import Artifact, ArtifactError, load_artifact
from .features import (ARREST_DIAGNOSTICS, ARREST_INPUTS, COMPONENTS, GEAR_DIAGNOSTICS, GEAR_INPUTS, GEARS, INPUTS,
                       MIRROR_OUTPUTS, NO_MIRROR, OUTPUTS, ROMS, arrest_features, gear_features)
from .neural.runtime import NET_ARRAYS, NeuralNet, NeuralScratch, net_from_arrays, net_step, new_scratch
from .sequences import Geometry

PASSED_WIRE_M = 1.0
ENGAGED_LOAD_N = 2.0e4
ENVELOPE_MARGIN = 0.05
N_GEAR_OUT, N_ARREST_OUT = len(OUTPUTS["nose"]), len(OUTPUTS["arrest"])
PAST_WIRE, PAYOUT_GEO = ARREST_INPUTS.index("past_wire_m"), ARREST_INPUTS.index("payout_geo_m")
# The frame's diagnostics (GroundState.diag): each gear's, then the arrest's.
DIAGNOSTICS = (*(f"{g}_{d}" for g in GEARS for d in GEAR_DIAGNOSTICS), *ARREST_DIAGNOSTICS)
DIAG = {n: i for i, n in enumerate(DIAGNOSTICS)}


class GroundRom(NamedTuple):
    """Frozen: the nets (ROMS order), geometry [m, body frame], wires [m] and envelopes."""
    nose: NeuralNet
    main: NeuralNet
    arrest: NeuralNet
    gear_points_b: np.ndarray   # (3, 3) GEARS' extended tire contact points
    pivot_b: np.ndarray         # (3,)
    throat_b: np.ndarray        # (3,) the throat with the hook at its deployed angle
    wires_x_m: np.ndarray       # (n,)
    sheave_half_span_m: float
    gear_lo: np.ndarray         # (2, n_gear_in): nose, main envelopes
    gear_hi: np.ndarray
    arrest_lo: np.ndarray       # (n_arrest_in,)
    arrest_hi: np.ndarray
    past_wire_floor_m: float    # farthest ahead of the wire seen in training (past_wire_m < 0)


class GroundState(NamedTuple):
    """Mutable, preallocated."""
    scratch: tuple              # NeuralScratch per COMPONENTS
    x_gear: np.ndarray          # (n_gear_in,)
    x_arrest: np.ndarray
    y_gear: np.ndarray          # (n_gear_out,)
    y_arrest: np.ndarray
    wrench: np.ndarray          # (6,) on the airframe: force [N], moment about the CG [N m], frame
    component_wrench: np.ndarray  # (4, 6) per COMPONENTS, frame
    diag: np.ndarray            # DIAGNOSTICS
    wire: np.ndarray            # (1,) int: wire ahead, 0-based, -1 none
    engaged: np.ndarray         # (1,) int
    yaw0: np.ndarray            # (1,) rad, the handover heading
    weight_setting_kg: np.ndarray  # (1,)
    outside: np.ndarray         # (4,) int: out-of-envelope frames per component
    first_outside_t: np.ndarray  # (4,) s, nan none
    first_outside_feature: np.ndarray  # (4,) int, -1 none


def _envelope(arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.asarray(arrays["x_min"], float), np.asarray(arrays["x_max"], float)
    pad = ENVELOPE_MARGIN * (hi - lo)
    return lo - pad, hi + pad


def ground_rom_from_artifact(art: Artifact) -> GroundRom:
    """The runtime model of a neural artifact (ArtifactError when something it needs is missing)."""
    for rom in ROMS:
        arrays = art.components.get(rom)
        if arrays is None:
            raise ArtifactError(f"{art.path}: no '{rom}' component (the ground ROMs are {', '.join(ROMS)})")
        missing = [k for k in (*NET_ARRAYS, "x_min", "x_max") if k not in arrays]
        if missing:
            raise ArtifactError(f"{art.path}: component '{rom}' lacks arrays {missing}")
        want_in, want_out = len(INPUTS[rom]), len(OUTPUTS[rom])
        if arrays["w_ih"].shape[1] != want_in or arrays["w2"].shape[0] != want_out:
            raise ArtifactError(f"{art.path}: component '{rom}' maps {arrays['w_ih'].shape[1]} inputs to "
                                f"{arrays['w2'].shape[0]} outputs; this version needs {want_in} -> {want_out}")
    try:
        geo = Geometry.from_meta(art.meta["geometry"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ArtifactError(f"{art.path}: meta 'geometry' missing or malformed ({exc})") from None
    nets = {rom: net_from_arrays(art.components[rom]) for rom in ROMS}
    env = {rom: _envelope(art.components[rom]) for rom in ROMS}
    return GroundRom(nets["nose"], nets["main"], nets["arrest"],
                     np.array([geo.gear_points_b[g] for g in GEARS], float), np.array(geo.pivot_b, float),
                     np.array(geo.throat_b, float), np.array(geo.wires_x_m, float), geo.sheave_half_span_m,
                     np.array([env["nose"][0], env["main"][0]]), np.array([env["nose"][1], env["main"][1]]),
                     env["arrest"][0], env["arrest"][1], float(art.components["arrest"]["x_min"][PAST_WIRE]))


def load_ground_rom(path) -> tuple[GroundRom, Artifact]:
    art = load_artifact(path, kind="neural")
    return ground_rom_from_artifact(art), art


def new_ground_state(model: GroundRom, yaw0_rad: float, weight_setting_kg: float) -> GroundState:
    nets = (model.nose, model.main, model.main, model.arrest)
    return GroundState(tuple(new_scratch(n) for n in nets), np.zeros(len(GEAR_INPUTS)), np.zeros(len(ARREST_INPUTS)),
                       np.zeros(N_GEAR_OUT), np.zeros(N_ARREST_OUT), np.zeros(6), np.zeros((4, 6)),
                       np.zeros(len(DIAGNOSTICS)), np.full(1, -2, np.int64), np.zeros(1, np.int64),
                       np.array([yaw0_rad]), np.array([weight_setting_kg]), np.zeros(4, np.int64), np.full(4, np.nan),
                       np.full(4, -1, np.int64))


@njit(cache=True)
def _check_envelope(outside, first_t, first_feature, c, t, x, lo, hi):
    """GroundState's envelope counters for component c (its arrays alone: a NamedTuple of arrays
    passed to a compiled call costs a reference count per array)."""
    for i in range(x.shape[0]):
        if x[i] < lo[i] or x[i] > hi[i]:
            outside[c] += 1
            if first_feature[c] < 0:
                first_feature[c] = i
                first_t[c] = t
            return


@njit(cache=True)
def _to_frame(r, y, sign, out):
    """Body-frame wrench y[:6] (mirrored by sign) -> frame."""
    for i in range(3):
        out[i] = 0.0
        out[3 + i] = 0.0
        for j in range(3):
            out[i] += r[i, j] * y[j] * sign[j]
            out[3 + i] += r[i, j] * y[3 + j] * sign[3 + j]


@njit(cache=True)
def _wire_ahead(model, x, r, start):
    xt = x[0] + r[0, 0] * model.throat_b[0] + r[0, 1] * model.throat_b[1] + r[0, 2] * model.throat_b[2]
    for k in range(max(start, 0), model.wires_x_m.shape[0]):
        if model.wires_x_m[k] > xt - PASSED_WIRE_M:
            return k
    return -1


@njit(cache=True, inline="always")
def _gear_frame(net, model, st, g, e, t, x, r):
    """Gear g (GEARS order) with its net and envelope e (0 nose, 1 main)."""
    mirror = g == 2
    gear_features(x, r, model.gear_points_b[g], st.yaw0[0], mirror, st.x_gear)
    _check_envelope(st.outside, st.first_outside_t, st.first_outside_feature, g, t, st.x_gear, model.gear_lo[e],
                    model.gear_hi[e])
    net_step(net, st.scratch[g], st.x_gear, st.y_gear)
    sign = MIRROR_OUTPUTS if mirror else NO_MIRROR
    _to_frame(r, st.y_gear, sign, st.component_wrench[g])
    for k in range(N_GEAR_OUT - 6):
        st.diag[g * (N_GEAR_OUT - 6) + k] = st.y_gear[6 + k] * sign[6 + k]


@njit(cache=True)
def ground_frame(model, st, t, x, r):
    """One frame of every ground ROM at scenario time t [s] for the airframe state x (13, rom/features)
    with attitude matrix r (body -> frame): st.wrench, st.component_wrench and st.diag."""
    if st.wire[0] == -2:
        st.wire[0] = _wire_ahead(model, x, r, 0)
    elif st.engaged[0] == 0 and st.wire[0] >= 0:
        st.wire[0] = _wire_ahead(model, x, r, st.wire[0])
    _gear_frame(model.nose, model, st, 0, 0, t, x, r)
    _gear_frame(model.main, model, st, 1, 1, t, x, r)
    _gear_frame(model.main, model, st, 2, 1, t, x, r)
    x_wire = model.wires_x_m[st.wire[0]] if st.wire[0] >= 0 else np.nan
    arrest_features(x, r, model.pivot_b, model.throat_b, st.yaw0[0], x_wire, model.sheave_half_span_m,
                    st.weight_setting_kg[0], st.x_arrest)
    st.x_arrest[PAST_WIRE] = max(st.x_arrest[PAST_WIRE], model.past_wire_floor_m)
    _check_envelope(st.outside, st.first_outside_t, st.first_outside_feature, 3, t, st.x_arrest, model.arrest_lo,
                    model.arrest_hi)
    net_step(model.arrest, st.scratch[3], st.x_arrest, st.y_arrest)
    _to_frame(r, st.y_arrest, NO_MIRROR, st.component_wrench[3])
    base = 3 * (N_GEAR_OUT - 6)
    for k in range(N_ARREST_OUT - 6):
        st.diag[base + k] = st.y_arrest[6 + k]
    if st.diag[base] > ENGAGED_LOAD_N and st.x_arrest[PAYOUT_GEO] > 0.0:  # the throat is past the wire
        st.engaged[0] = 1
    for i in range(6):
        st.wrench[i] = (st.component_wrench[0, i] + st.component_wrench[1, i] + st.component_wrench[2, i]
                        + st.component_wrench[3, i])


def envelope_report(st: GroundState, t_s: float | None = None) -> dict:
    """The envelope monitor's JSON: per component, frames outside and the first (time, feature)."""
    out = {}
    for c, comp in enumerate(COMPONENTS):
        names = ARREST_INPUTS if comp == "arrest" else GEAR_INPUTS
        f = int(st.first_outside_feature[c])
        out[comp] = {"frames_outside": int(st.outside[c]),
                     "first_t_s": None if f < 0 else float(st.first_outside_t[c]),
                     "first_feature": None if f < 0 else names[f]}
    return out


@njit(cache=True)
def ground_frames(model, st, ts, xs, rs, wrenches):
    """ground_frame over recorded frames (ts (n,), xs (n, 13), rs (n, 3, 3)) -> wrenches (n, 6)."""
    for k in range(ts.shape[0]):
        ground_frame(model, st, ts[k], xs[k], rs[k])
        wrenches[k] = st.wrench
