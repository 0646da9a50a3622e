"""The ground-load ROMs at run time (torch-free, compiled, allocation-free): one frame of every
component together, from the airframe's state to the ground wrench on it.

`load_ground_rom(path, setup, neural_gears)` reads an artifact into a frozen GroundRom (nets,
geometry, envelope, and the lumped components of the full-order setup; `for_case` swaps them for a
case's) and `new_ground_state` preallocates its mutable state; `ground_frame(model, state, t, x, r)`
is the frame, FRAME_S long (`handle_frame` the same on a rom.handle Handle, for calls from Python).
Frame and state layout: rom/features.py.

A POD-ECSW artifact (`ground_rom_from_pod_artifact`) puts the reduced wire (rom/pod/arresting_gear.py)
in the lumped arresting gear's place, behind one seam (arresting_gear_engage, arresting_gear_step).

The gears are the full-order gears stepped on their own (rom/lumped/landing_gear.py; the
artifact's gear nets, NeuralLandingGears, with neural_gears), behind the seam landing_gears_frame. The arrest's loads are physics too: the lumped arresting
gear (rom/lumped/arresting_gear.py) pulls on the throat of the lumped hook (rom/lumped/hook.py),
which swings about its pivot under that pull, its hold-down damper and the deck, and passes the
loads to the airframe, and its stress is the full-order hook's beams' under those loads and its
motion (rom/lumped/hook_stress.py). The wire is caught where the throat of the hook at its deployed
angle crosses the wire's line no higher above the deck than the pendant (the rigid deployed hook at
or into the deck: its point is on the deck); a wire crossed higher is flown over. The arrest's
features, checked against the envelope of a neural set's arrest net (it is not run), see the wire
ahead as in training (the full-order rule: the one the throat has not passed by PASSED_WIRE_M, the
caught one once engaged); further ahead of the wire than any training run started, the distance to
it is held at that farthest distance.

Envelope monitor: a net's feature outside the range seen in training (widened by ENVELOPE_MARGIN of
that range; the arrest's: a neural set's training range, none for a POD-ECSW set) counts an
out-of-envelope frame for its component (the lumped components are the
full-order laws and do not extrapolate: the lumped gears count none); the first one's time and
feature are kept, so the run can say where it extrapolated.
"""

from __future__ import annotations

import json
import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.core import types
from numba.extending import overload

from fullorder.elements.tire import TIRE_PARAMETERS

from .artifact import Artifact, ArtifactError, load_artifact
from .features import (ARREST_DIAGNOSTICS, ARREST_INPUTS, COMPONENTS, GEAR_DIAGNOSTICS, GEAR_INPUTS, GEARS, INPUTS,
                       MIRROR_OUTPUTS, NO_MIRROR, OUTPUTS, ROMS, _point, arrest_features, gear_features)
from .lumped.arresting_gear import (LumpedArrestingGear, LumpedArrestState, line_width, lumped_arrest_step,
                                    lumped_arresting_gear, lumped_line,
                                    lumped_engage, new_lumped_state)
from .lumped.hook import (LumpedHook, LumpedHookState, hook_throat, lumped_hook, lumped_hook_step, lumped_hook_stress_Pa,
                          new_hook_state)
from .lumped.landing_gear import (LumpedGearState, LumpedLandingGears, lumped_gears_step, lumped_landing_gears,
                                  new_gear_state)
from .pod.arresting_gear import (POD_ARRAYS, THROAT_FEATURES, PodArrestingGear, PodArrestState, new_pod_state,
                                 pod_arrest_step, pod_arresting_gear_from_arrays, pod_engage, pod_for_setup)
from .neural.runtime import NET_ARRAYS, NeuralNet, net_array_errors, net_from_arrays, net_step, new_scratch
from .sequences import Geometry

FRAME_S = 1.0e-3  # s, the frame every ground ROM steps at (the nets' training frame)
PASSED_WIRE_M = 1.0
ENVELOPE_MARGIN = 0.05
N_GEAR_OUT = len(OUTPUTS["nose"])
PAST_WIRE = ARREST_INPUTS.index("past_wire_m")
TIRE_ROLL = TIRE_PARAMETERS.index("roll_x")
HOOK_STRESS = ARREST_DIAGNOSTICS.index("hook_stress_Pa")
HOOK_PITCH, POINT_HEIGHT = ARREST_DIAGNOSTICS.index("hook_pitch_rad"), ARREST_DIAGNOSTICS.index("point_height_m")
# The frame's diagnostics (GroundState.diag): each gear's, then the arrest's.
DIAGNOSTICS = (*(f"{g}_{d}" for g in GEARS for d in GEAR_DIAGNOSTICS), *ARREST_DIAGNOSTICS)
DIAG = {n: i for i, n in enumerate(DIAGNOSTICS)}


class NeuralLandingGears(NamedTuple):
    """Frozen: the gears as the artifact's nets (for comparison with the lumped gears)."""
    nose: NeuralNet
    main: NeuralNet             # the left main; the right one is it mirrored
    points_b: np.ndarray        # (3, 3) GEARS' extended tire contact points [m, body frame]
    lo: np.ndarray              # (2, n_gear_in): nose, main envelopes
    hi: np.ndarray


class NeuralGearState(NamedTuple):
    """Mutable, preallocated: the gear nets' work."""
    scratch: tuple              # NeuralScratch per GEARS
    x: np.ndarray               # (n_gear_in,) a gear's features
    y: np.ndarray               # (n_gear_out,) its outputs


class GroundRom(NamedTuple):
    """Frozen: geometry [m, body frame], wires [m], the arrest's envelope (a neural set's arrest
    net's training range), and the lumped components (the gears: lumped, or the nets)."""
    pivot_b: np.ndarray         # (3,)
    throat_b: np.ndarray        # (3,) the throat with the hook at its deployed angle
    wires_x_m: np.ndarray       # (n,)
    sheave_half_span_m: float
    arrest_lo: np.ndarray       # (n_arrest_in,)
    arrest_hi: np.ndarray
    past_wire_floor_m: float    # farthest ahead of the wire seen in training (past_wire_m < 0)
    arresting_gear: LumpedArrestingGear | PodArrestingGear
    hook: LumpedHook
    landing_gears: LumpedLandingGears | NeuralLandingGears


class GroundState(NamedTuple):
    """Mutable, preallocated."""
    x_arrest: np.ndarray        # (n_arrest_in,) the arrest's features (for the envelope monitor)
    wrench: np.ndarray          # (6,) on the airframe: force [N], moment about the CG [N m], frame
    component_wrench: np.ndarray  # (4, 6) per COMPONENTS, frame
    diag: np.ndarray            # DIAGNOSTICS
    wire: np.ndarray            # (1,) int: the arrest net's wire ahead (or caught), 0-based, -1 none
    next_wire: np.ndarray       # (1,) int: the next wire line the throat will cross, 0-based
    engaged: np.ndarray         # (1,) int
    throat: np.ndarray          # (6,) the deployed hook's throat: position [m], velocity [m/s], frame
    hook_force: np.ndarray      # (3,) N, the cables' pull on the throat, frame
    hook: LumpedHookState
    gear: LumpedArrestState | PodArrestState
    gears: LumpedGearState | NeuralGearState
    yaw0: np.ndarray            # (1,) rad, the handover heading
    weight_setting_kg: np.ndarray  # (1,)
    outside: np.ndarray         # (4,) int: out-of-envelope frames per component
    first_outside_t: np.ndarray  # (4,) s, nan none
    first_outside_feature: np.ndarray  # (4,) int, -1 none


def _envelope(arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.asarray(arrays["x_min"], float), np.asarray(arrays["x_max"], float)
    pad = ENVELOPE_MARGIN * (hi - lo)
    return lo - pad, hi + pad


def ground_rom_from_artifact(art: Artifact, setup, neural_gears: bool = False) -> GroundRom:
    """The runtime model of a neural artifact (ArtifactError when something it needs is missing)
    with the lumped arresting gear and landing gears of the full-order setup (fullorder.arrest
    ArrestSetup); neural_gears: the artifact's gear nets instead of the lumped gears."""
    for rom in ROMS:
        arrays = art.components.get(rom)
        if arrays is None:
            raise ArtifactError(f"{art.path}: no '{rom}' component (the ground ROMs are {', '.join(ROMS)})")
        missing = [k for k in (*NET_ARRAYS, "x_min", "x_max") if k not in arrays]
        if missing:
            raise ArtifactError(f"{art.path}: component '{rom}' lacks arrays {missing}")
        errors = net_array_errors(arrays, len(INPUTS[rom]), len(OUTPUTS[rom]))
        if errors:
            raise ArtifactError(f"{art.path}: component '{rom}' (a net of {len(INPUTS[rom])} inputs and "
                                f"{len(OUTPUTS[rom])} outputs in this version): {'; '.join(errors[:3])}")
    try:
        geo = Geometry.from_meta(art.meta["geometry"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ArtifactError(f"{art.path}: meta 'geometry' missing or malformed ({exc})") from None
    env = {rom: _envelope(art.components[rom]) for rom in ROMS}
    gears = (NeuralLandingGears(net_from_arrays(art.components["nose"]), net_from_arrays(art.components["main"]),
                                np.array([geo.gear_points_b[g] for g in GEARS], float),
                                np.array([env["nose"][0], env["main"][0]]), np.array([env["nose"][1], env["main"][1]]))
             if neural_gears else _landing_gears(setup))
    return GroundRom(np.array(geo.pivot_b, float),
                     np.array(geo.throat_b, float), np.array(geo.wires_x_m, float), geo.sheave_half_span_m,
                     env["arrest"][0], env["arrest"][1], float(art.components["arrest"]["x_min"][PAST_WIRE]),
                     _arresting_gear(setup), _hook(setup), gears)


_BUILT: dict[tuple, object] = {}  # (builder, its configuration) -> a lumped component


def _built(builder, arg, *tables):
    """builder(arg), built once per configuration of the named tables (up to a few ms each)."""
    key = (builder.__name__, json.dumps(tables, sort_keys=True, default=str))
    if key not in _BUILT:
        _BUILT[key] = builder(arg)
    return _BUILT[key]


def _landing_gears(setup) -> LumpedLandingGears:
    return _built(lumped_landing_gears, setup, setup.landing_gear, setup.aircraft["gear"])


def _hook(setup) -> LumpedHook:
    return _built(lumped_hook, setup, setup.hook, setup.aircraft["hook"])


def _lumped_gear_of(setup) -> LumpedArrestingGear:
    return lumped_arresting_gear(setup.arresting_gear, setup.hook["contact"]["cable_friction"])


def _arresting_gear(setup) -> LumpedArrestingGear:
    return _built(_lumped_gear_of, setup, setup.arresting_gear, setup.hook["contact"])


def for_case(model: GroundRom, setup, yaw0_rad: float) -> GroundRom:
    """model for one case: the lumped arresting gear and gears of its setup (its engine setting),
    the tires rolling along the heading yaw0_rad [rad] (the full-order tires' fixed roll axis); gear
    nets stay."""
    gears = model.landing_gears
    if isinstance(gears, LumpedLandingGears):
        gears = _landing_gears(setup)
        par = gears.tires.par.copy()
        par[:, TIRE_ROLL:TIRE_ROLL + 3] = math.cos(yaw0_rad), math.sin(yaw0_rad), 0.0
        gears = gears._replace(tires=gears.tires._replace(par=par))
    gear = (pod_for_setup(model.arresting_gear, setup) if isinstance(model.arresting_gear, PodArrestingGear)
            else _arresting_gear(setup))
    return model._replace(arresting_gear=gear, landing_gears=gears, hook=_hook(setup))


def ground_rom_from_pod_artifact(art: Artifact, setup) -> GroundRom:
    """The runtime model of a POD-ECSW artifact (ArtifactError when it does not fit the setup): the
    reduced wire as the arresting gear, with the lumped hook and landing gears of the full-order
    setup; no nets (and no envelope for the arrest's features)."""
    arrays = art.components.get("arresting_gear")
    if arrays is None:
        raise ArtifactError(f"{art.path}: no 'arresting_gear' component (a POD-ECSW set reduces the arresting gear)")
    missing = [k for k in POD_ARRAYS if k not in arrays]
    if missing:
        raise ArtifactError(f"{art.path}: component 'arresting_gear' lacks arrays {missing}")
    try:
        geo = Geometry.from_meta(art.meta["geometry"])
        gear = pod_arresting_gear_from_arrays(arrays, setup, ENVELOPE_MARGIN)
    except (KeyError, TypeError, ValueError) as exc:
        raise ArtifactError(f"{art.path}: {exc}") from None
    n_arrest = len(ARREST_INPUTS)
    return GroundRom(np.array(geo.pivot_b, float), np.array(geo.throat_b, float), np.array(geo.wires_x_m, float),
                     geo.sheave_half_span_m, np.full(n_arrest, -np.inf), np.full(n_arrest, np.inf), -np.inf, gear,
                     _hook(setup), _landing_gears(setup))


def ground_rom_of(art: Artifact, setup, neural_gears: bool = False) -> GroundRom:
    """The runtime model of an artifact of either kind (neural_gears: a neural set's gear nets)."""
    if art.kind == "pod":
        if neural_gears:
            raise ArtifactError(f"{art.path}: a POD-ECSW set has no gear nets (--neural-gears needs a neural artifact)")
        return ground_rom_from_pod_artifact(art, setup)
    return ground_rom_from_artifact(art, setup, neural_gears)


def load_ground_rom(path, setup, neural_gears: bool = False) -> tuple[GroundRom, Artifact]:
    """The runtime model of the artifact at path, either kind, and the artifact."""
    art = load_artifact(path)
    return ground_rom_of(art, setup, neural_gears), art


def new_ground_state(model: GroundRom, yaw0_rad: float, weight_setting_kg: float) -> GroundState:
    gear = (new_pod_state(model.arresting_gear) if isinstance(model.arresting_gear, PodArrestingGear)
            else new_lumped_state(model.arresting_gear))
    lg = model.landing_gears
    gears = (NeuralGearState(tuple(new_scratch(n) for n in (lg.nose, lg.main, lg.main)), np.zeros(len(GEAR_INPUTS)),
                             np.zeros(N_GEAR_OUT)) if isinstance(lg, NeuralLandingGears) else new_gear_state())
    return GroundState(np.zeros(len(ARREST_INPUTS)), np.zeros(6),
                       np.zeros((4, 6)), np.zeros(len(DIAGNOSTICS)), np.full(1, -2, np.int64), np.full(1, -1, np.int64),
                       np.zeros(1, np.int64), np.zeros(6), np.zeros(3), new_hook_state(model.hook), gear,
                       gears, np.array([yaw0_rad]),
                       np.array([weight_setting_kg]), np.zeros(4, np.int64), np.full(4, np.nan),
                       np.full(4, -1, np.int64))


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _to_frame(r, y, sign, out):
    """Body-frame wrench y[:6] (mirrored by sign) -> frame."""
    for i in range(3):
        out[i] = 0.0
        out[3 + i] = 0.0
        for j in range(3):
            out[i] += r[i, j] * y[j] * sign[j]
            out[3 + i] += r[i, j] * y[3 + j] * sign[3 + j]


@njit(cache=True, inline="always")
def _wire_ahead(throat_b, wires, x, r, start):
    xt = x[0] + r[0, 0] * throat_b[0] + r[0, 1] * throat_b[1] + r[0, 2] * throat_b[2]
    for k in range(max(start, 0), wires.shape[0]):
        if wires[k] > xt - PASSED_WIRE_M:
            return k
    return -1


@njit(cache=True, inline="always")
def _lumped_gears_frame(gears_m, g, t, x, r, yaw0, outside, first_t, first_feature, cw, d):
    """The lumped gears over the coming frame: their wrenches (frame) into cw (st.component_wrench)
    and loads into d (st.diag); they count no envelope frames (the full-order laws)."""
    lumped_gears_step(gears_m, g, x, r, FRAME_S)
    n = N_GEAR_OUT - 6
    gw, gl = g.wrench, g.load
    for k in range(3):
        for i in range(6):
            cw[k, i] = gw[k, i]
        for i in range(n):
            d[k * n + i] = gl[k, i]


@njit(cache=True, inline="always")
def _neural_gears_frame(gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d):
    """The gear nets over the coming frame (each at its contact point, the right main the left one
    mirrored): their wrenches (frame) into cw (st.component_wrench), loads into d (st.diag), and
    their envelope counters (st.outside, st.first_outside_t, st.first_outside_feature)."""
    nose, main, points_b, lo, hi = gears_m.nose, gears_m.main, gears_m.points_b, gears_m.lo, gears_m.hi
    scratch, xg, yg = gears_s.scratch, gears_s.x, gears_s.y
    for g in range(3):
        mirror, e = g == 2, min(g, 1)
        gear_features(x, r, points_b[g], yaw0, mirror, xg)
        _check_envelope(outside, first_t, first_feature, g, t, xg, lo[e], hi[e])
        net_step(nose if g == 0 else main, scratch[g], xg, yg)
        sign = MIRROR_OUTPUTS if mirror else NO_MIRROR
        _to_frame(r, yg, sign, cw[g])
        for k in range(N_GEAR_OUT - 6):
            d[g * (N_GEAR_OUT - 6) + k] = yg[6 + k] * sign[6 + k]


def _is(typ, cls) -> bool:
    return isinstance(typ, types.BaseNamedTuple) and typ.instance_class is cls


# The arresting-gear seam: the frame engages and steps whichever arresting gear the model holds,
# chosen at compile time by its type. Not inlined: inlined (inline="always"), these seams and
# ground_frame took the ROM trap's compile from 70 to 107 s for 1.6 ms of its 12.8 (measured).


def arresting_gear_engage(gear_m, gear_s, wire_x_m, throat):
    """The arresting-gear seam, compiled only: the wire at wire_x_m [m] caught with the throat at
    throat (6,) [m, m/s, frame], by the lumped gear or the POD-ECSW wire (whichever the model holds)."""
    raise TypeError("arresting_gear_engage is compiled only")


def arresting_gear_step(gear_m, gear_s, throat, throat_vel, dt, force_out):
    """The arresting-gear seam, compiled only: advance by dt [s] with the throat at throat (3,) [m]
    moving at throat_vel (3,) [m/s]; force_out (3,) = the pull on the throat [N, frame]."""
    raise TypeError("arresting_gear_step is compiled only")


def arresting_gear_line(gear_m, gear_s, out):
    """The arresting-gear seam, compiled only: the cables' state for drawing into out
    (arresting_gear_line_width; rom.lumped.arresting_gear.lumped_line); a POD-ECSW wire writes nan."""
    raise TypeError("arresting_gear_line is compiled only")


def arresting_gear_line_width(gear_m) -> int:
    """The length of an arresting_gear_line row: the lumped gear's nodes, or 1 (a POD-ECSW wire)."""
    return line_width(gear_m) if isinstance(gear_m, LumpedArrestingGear) else 1


@overload(arresting_gear_engage, jit_options={"cache": True, "error_model": "numpy"})
def _engage_impl(gear_m, gear_s, wire_x_m, throat):
    if _is(gear_m, LumpedArrestingGear):
        return lambda gear_m, gear_s, wire_x_m, throat: lumped_engage(gear_m, gear_s, wire_x_m, throat)
    if _is(gear_m, PodArrestingGear):
        return lambda gear_m, gear_s, wire_x_m, throat: pod_engage(gear_m, gear_s, wire_x_m, throat)
    return None


@overload(arresting_gear_line, jit_options={"cache": True, "error_model": "numpy"})
def _line_impl(gear_m, gear_s, out):
    if _is(gear_m, LumpedArrestingGear):
        return lambda gear_m, gear_s, out: lumped_line(gear_s, out)

    def no_line(gear_m, gear_s, out):
        out[0] = np.nan
    return no_line


@overload(arresting_gear_step, jit_options={"cache": True, "error_model": "numpy"})
def _step_impl(gear_m, gear_s, throat, throat_vel, dt, force_out):
    if _is(gear_m, LumpedArrestingGear):
        return lambda gear_m, gear_s, throat, throat_vel, dt, force_out: lumped_arrest_step(
            gear_m, gear_s, throat, throat_vel, dt, force_out)
    if _is(gear_m, PodArrestingGear):
        return lambda gear_m, gear_s, throat, throat_vel, dt, force_out: pod_arrest_step(
            gear_m, gear_s, throat, throat_vel, dt, force_out)
    return None


# The landing-gears seam: the frame steps whichever gears the model holds (the lumped gears or the
# gear nets), chosen at compile time by their type, so that the lumped frame carries no code of the
# nets' (with a run-time flag, its untaken branch cost the ROM trap 0.6 us a frame, measured).
# Inlined: called, passing the gears' NamedTuples cost the trap 1.6 ms of its 13 (a reference count
# per array in them). When the helpers behind it still took whole NamedTuples, numba 0.68 inlining
# it computed wrong gear loads; tests/test_rom_neural.py checks that the frame's gear loads are the
# lumped gears' own.


def landing_gears_frame(gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d):
    """The landing-gears seam, compiled only: the gears (lumped or nets, whichever the model holds)
    over the frame at time t [s] for the airframe state x with attitude r: wrenches (frame) into cw,
    loads into d, the nets' envelope counters into outside, first_t, first_feature."""
    raise TypeError("landing_gears_frame is compiled only")


@overload(landing_gears_frame, inline="always", jit_options={"cache": True, "error_model": "numpy"})
def _gears_impl(gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d):
    if _is(gears_m, LumpedLandingGears):
        return lambda gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d: _lumped_gears_frame(
            gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d)
    if _is(gears_m, NeuralLandingGears):
        return lambda gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d: _neural_gears_frame(
            gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d)
    return None


@njit(cache=True, inline="always")
def _catch(wires, throat, engaged, next_wire, wire, gear_m, gear_s, hook_s):
    """Engagement at the wire lines (wires [m]) the deployed hook's throat (st.throat) has crossed
    since the last frame: caught with it at or below the pendant's height (frame z at or below it:
    z down), else flown over; the cables then pay out from the lumped hook's throat."""
    while engaged[0] == 0 and 0 <= next_wire[0] < wires.shape[0] and throat[0] > wires[next_wire[0]]:
        k = next_wire[0]
        if throat[2] >= gear_m.sheave_z_m:
            arresting_gear_engage(gear_m, gear_s, wires[k], hook_s.throat)
            engaged[0] = 1
            wire[0] = k
        else:
            next_wire[0] = k + 1


@njit(cache=True, inline="always")
def _arrest_frame(hook_m, hook_s, gear_m, gear_s, x, r, f, cw, d):
    """The lumped gear's pull f (st.hook_force) on the throat of the lumped hook, which passes it
    (with the deck's force on its point and the hold-down's reaction) to the airframe: the arrest's
    wrench (frame, moment about the CG) into cw (st.component_wrench) and its load diagnostics into
    d (st.diag)."""
    throat = hook_s.throat
    arresting_gear_step(gear_m, gear_s, throat[:3], throat[3:], FRAME_S, f)
    lumped_hook_step(hook_m, hook_s, x, r, f, FRAME_S)
    hw = hook_s.wrench
    for i in range(6):
        cw[3, i] = hw[i]
    base = 3 * (N_GEAR_OUT - 6)
    d[base] = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
    d[base + 1], d[base + 2] = gear_s.tension[0], gear_s.tension[1]
    d[base + 3], d[base + 4] = gear_s.purchase[0], gear_s.purchase[1]
    d[base + 5] = gear_s.crosshead[0]
    d[base + HOOK_PITCH] = hook_s.angle[0] - hook_m.deployed_rad  # negative: swung up
    d[base + HOOK_STRESS] = lumped_hook_stress_Pa(hook_m, hook_s)
    d[base + POINT_HEIGHT] = -hook_s.point[2]


@njit(cache=True, error_model="numpy")
def ground_frame(model, st, t, x, r):
    """One frame of every ground ROM at scenario time t [s] for the airframe state x (13, rom/features)
    with attitude matrix r (body -> frame): st.wrench, st.component_wrench and st.diag."""
    # Every field of the model and the state is taken out here, in the entry block, and the helpers
    # are given what they use: a field of a NamedTuple read in a branch or a loop, or a NamedTuple
    # passed on, costs a reference count per array in it (the wire's three counters read in their
    # branches cost 1.4 us a frame, measured). The real-time path is compiled with numpy's error
    # model: Python's raises ZeroDivisionError from every division, and those exits keep numba from
    # pruning the reference counts (the ROM trap 27 % faster without; a division by zero gives inf
    # or nan, which ends the trap diverged).
    hook_m, hook_s, gear_m, gear_s, wires = model.hook, st.hook, model.arresting_gear, st.gear, model.wires_x_m
    gears_m, gears_s, throat, cw, d = model.landing_gears, st.gears, st.throat, st.component_wrench, st.diag
    throat_b, wire, next_wire, engaged = model.throat_b, st.wire, st.next_wire, st.engaged
    xa = st.x_arrest
    outside, first_t, first_feature = st.outside, st.first_outside_t, st.first_outside_feature
    yaw0, w, pull = st.yaw0[0], st.wrench, st.hook_force
    arrest_lo, arrest_hi, past_wire_floor_m = model.arrest_lo, model.arrest_hi, model.past_wire_floor_m
    pivot_b, half_span_m, setting_kg = model.pivot_b, model.sheave_half_span_m, st.weight_setting_kg[0]
    throat[0], throat[1], throat[2], throat[3], throat[4], throat[5] = _point(x, r, throat_b)
    if wire[0] == -2:
        wire[0] = _wire_ahead(throat_b, wires, x, r, 0)
        next_wire[0] = 0
        while next_wire[0] < wires.shape[0] and wires[next_wire[0]] < throat[0]:
            next_wire[0] += 1
    elif engaged[0] == 0 and wire[0] >= 0:
        wire[0] = _wire_ahead(throat_b, wires, x, r, wire[0])
    hook_throat(hook_m, hook_s, x, r)
    _catch(wires, throat, engaged, next_wire, wire, gear_m, gear_s, hook_s)
    landing_gears_frame(gears_m, gears_s, t, x, r, yaw0, outside, first_t, first_feature, cw, d)
    x_wire = wires[wire[0]] if wire[0] >= 0 else np.nan
    arrest_features(x, r, pivot_b, throat_b, yaw0, x_wire, half_span_m, setting_kg, xa)
    xa[PAST_WIRE] = max(xa[PAST_WIRE], past_wire_floor_m)
    _check_envelope(outside, first_t, first_feature, 3, t, xa, arrest_lo, arrest_hi)
    _arrest_frame(hook_m, hook_s, gear_m, gear_s, x, r, pull, cw, d)
    for i in range(6):
        w[i] = cw[0, i] + cw[1, i] + cw[2, i] + cw[3, i]


def envelope_report(st: GroundState, t_engage_s: float | None, frame_s: float) -> dict:
    """The envelope monitor's JSON: per component, frames outside and the first (time [s, the trap's
    clock], feature); with a POD-ECSW arresting gear, its throat against the training paths (its
    clock starts one frame of frame_s before the engagement at t_engage_s) and `failed_frames`, the
    frames whose reduced Newton failed at every step cut."""
    out = {}
    for c, comp in enumerate(COMPONENTS):
        names = ARREST_INPUTS if comp == "arrest" else GEAR_INPUTS
        f = int(st.first_outside_feature[c])
        out[comp] = {"frames_outside": int(st.outside[c]),
                     "first_t_s": None if f < 0 else float(st.first_outside_t[c]),
                     "first_feature": None if f < 0 else names[f]}
    if isinstance(st.gear, PodArrestState):  # the reduced wire's throat against its training paths
        g = st.gear
        f = int(g.first_outside[1])
        first = None if f < 0 or t_engage_s is None else t_engage_s - frame_s + float(g.first_outside[0])
        out["arrest"] = {"frames_outside": int(g.outside[0]),
                         "first_t_s": first,
                         "first_feature": None if f < 0 else THROAT_FEATURES[f],
                         "failed_frames": int(g.failed[0])}
    out["frames_outside_total"] = sum(v["frames_outside"] for v in out.values())
    return out


@njit(cache=True, error_model="numpy")
def handle_frame(h, t, x, r):
    """ground_frame on a rom.handle Handle of (GroundRom, GroundState): the per-frame call from Python."""
    ground_frame(h.model, h.state, t, x, r)


@njit(cache=True, error_model="numpy")
def ground_frames(model, st, ts, xs, rs, wrenches):
    """ground_frame over recorded frames (ts (n,), xs (n, 13), rs (n, 3, 3)) -> wrenches (n, 6)."""
    for k in range(ts.shape[0]):
        ground_frame(model, st, ts[k], xs[k], rs[k])
        wrenches[k] = st.wrench
