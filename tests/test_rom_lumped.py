"""The lumped components (rom/lumped): the arresting gear's momentum balance of its cables and
crosshead, quasi-static equilibrium with the engine and symmetry of a centred pull, no force
before the throat reaches the wire, the slide through the throat, the pendant's transverse waves
against the wave equation, the wire supports under them, and no allocation in steady-state
stepping; the landing gears
against the full-order gears on the same prescribed touchdown; the struck string's pull at the catch
against Smith's solution; the hook's swing, stress and what it passes on to the airframe against
the full-order hook on the same prescribed airframe path and pull, and its momentum at a deck strike."""

import math

import numpy as np
import pytest
from numba import njit
from numba.core.runtime import rtsys
from scipy.spatial.transform import Rotation

from hil.config import load_config
from rom.lumped.arresting_gear import (PENDANT_MODES, lumped_arrest_step, lumped_arresting_gear, lumped_engage,
                                      new_lumped_state, pendant_modes_kick, pendant_modes_step, pendant_shape,
                                      smith_impact)
from rom.lumped.hook import lumped_hook_step, lumped_hook_stress_Pa

WIRE_X_M = 67.0
FRAME_S = 1.0e-3


def _model():
    cfg = load_config()
    return lumped_arresting_gear(cfg.arresting_gear, cfg.hook["contact"]["cable_friction"])


def _throat_path(n: int, speed_mps: float, decel_mps2: float, y_m: float):
    """A throat that starts 1 m short of the wire on the pendant's line and slows uniformly to rest."""
    m = _model()
    t = np.arange(n) * FRAME_S
    v = np.maximum(speed_mps - decel_mps2 * t, 0.0)
    x = WIRE_X_M - 1.0 + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * FRAME_S)])
    pos = np.column_stack([x, np.full(n, y_m), np.full(n, m.sheave_z_m)])
    vel = np.column_stack([v, np.zeros(n), np.zeros(n)])
    return m, pos, vel


@njit
def _drive(m, st, pos, vel, dt, forces, momentum, impulse):
    for k in range(pos.shape[0]):
        if np.isnan(st.wire_x[0]) and pos[k, 0] > WIRE_X_M:
            lumped_engage(m, st, WIRE_X_M, pos[k])
        lumped_arrest_step(m, st, pos[k], vel[k], dt, forces[k])
        p = m.crosshead_kg * st.crosshead[1]
        for s in range(2):
            for j in range(m.mass.shape[0]):
                p += m.mass[j] * st.v[s, j]
        momentum[k] = p
        impulse[k] = dt * (st.tension[0] + st.tension[1] - st.engine_N[0])


def _run(m, pos, vel):
    n = pos.shape[0]
    st = new_lumped_state(m)
    forces, momentum, impulse = np.zeros((n, 3)), np.zeros(n), np.zeros(n)
    _drive(m, st, pos, vel, FRAME_S, forces, momentum, impulse)
    return st, forces, momentum, impulse


def test_the_cables_momentum_changes_by_the_impulse_of_throat_tension_less_engine_force():
    m, pos, vel = _throat_path(3000, 60.0, 25.0, 3.0)
    st, forces, momentum, impulse = _run(m, pos, vel)
    before = pos[:, 0] <= WIRE_X_M
    assert np.all(forces[before] == 0.0)
    assert st.crosshead[0] > 40.0  # a whole run-out
    # From the first frame well off the battery stop (which is the one external force besides the
    # throat and the engine) to the end.
    k1 = int(np.argmax(np.abs(momentum) > 1.0)) + 100
    gained = momentum[-1] - momentum[k1]
    assert gained == pytest.approx(impulse[k1 + 1:].sum(), rel=1e-9, abs=1e-6 * np.abs(impulse).sum())


def test_a_slow_centred_pull_is_symmetric_and_balances_the_engine():
    m, pos, vel = _throat_path(20000, 2.0, 0.0, 0.0)
    st, forces, _, _ = _run(m, pos, vel)
    assert st.tension[0] == pytest.approx(st.tension[1], rel=1e-12)
    assert abs(forces[-1, 1]) < 1e-6 * np.linalg.norm(forces[-1])
    # Quasi-static: the cables' pull on the crosshead equals the engine's force (inertia and the
    # dashpots' share well under a percent at 2 m/s).
    assert st.tension.sum() == pytest.approx(st.engine_N[0], rel=0.01)
    # The pull on the throat is the two tensions along the pendant's sides, less the rope's ring from
    # the catch (its slope at the throat of the order of 2 m/s over the 200 m/s of its waves).
    sheaves = np.array([[WIRE_X_M, -m.half_span_m, m.sheave_z_m], [WIRE_X_M, m.half_span_m, m.sheave_z_m]])
    d = sheaves - pos[-1]
    expect = sum(st.tension[s] * d[s] / np.linalg.norm(d[s]) for s in range(2))
    np.testing.assert_allclose(forces[-1], expect, rtol=5e-3)


@pytest.mark.parametrize("friction", [0.0, 0.1])
def test_an_off_centre_pull_slides_the_pendant_under_the_capstan_law_toward_the_centreline(friction):
    """Caught 3 m to starboard and pulled slowly: held where it caught it, the pendant's long side
    would go slack (both cables pay out alike, into one crosshead) and the short one pull the throat
    away from the centreline; it slides through the throat instead, until the sides' tensions are equal (frictionless) or in the
    capstan ratio exp(mu theta), theta the rope's turn at the throat, and the pull's lateral part
    points to the centreline (port, -y)."""
    m, pos, vel = _throat_path(20000, 2.0, 0.0, 3.0)
    m = m._replace(throat_friction=friction)
    st, forces, _, _ = _run(m, pos, vel)
    sheaves = np.array([[WIRE_X_M, -m.half_span_m, m.sheave_z_m], [WIRE_X_M, m.half_span_m, m.sheave_z_m]])
    d = sheaves - pos[-1]
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    theta = math.pi - math.acos(u[0] @ u[1])
    # Each side's elastic stretch (its tension over the common stiffness) at the frame's end, the
    # last substep's motion on top of the slide's ratio (with friction +3.2 % at the 0.5 ms substep,
    # +1.5 % at 0.25 ms); the frame's mean tensions with the dashpots (+2.0 %).
    stretch = st.work[:, 0] - st.u[:, 0]
    assert stretch[1] / stretch[0] == pytest.approx(math.exp(friction * theta), rel=0.04)
    assert st.tension[1] / st.tension[0] == pytest.approx(math.exp(friction * theta), rel=0.03)
    assert forces[-1, 1] < (-0.05 if friction == 0.0 else 0.0) * np.linalg.norm(forces[-1])
    # The rope went into the short (starboard) side, metres of it; the pendant's length is kept.
    caught = pos[np.argmax(pos[:, 0] > WIRE_X_M)]
    share0 = np.linalg.norm(sheaves - caught, axis=1)
    assert st.rest[1] - share0[1] > 1.0
    assert st.rest.sum() == pytest.approx(share0.sum(), rel=1e-12)
    assert st.tension.sum() == pytest.approx(st.engine_N[0], rel=0.01)


@njit
def _pull_side(modes, length_m, speed_mps, tension_N, kg_m, h, out):
    """A pendant side at rest along y from its sheave (the origin) to the throat at y = length_m,
    the throat pulled along x at speed_mps from t = 0: out[k] = t [s], the rope's angle at the throat
    off its line [rad], its length beyond the chord [m]."""
    a, rates = np.zeros((modes, 3)), np.zeros((modes, 3))
    chord, shape = np.zeros(3), np.zeros(5)
    pendant_modes_kick(rates, np.array([speed_mps, 0.0, 0.0]), np.zeros(3))
    for k in range(out.shape[0]):
        t = (k + 1) * h
        ln = math.sqrt(length_m ** 2 + (speed_mps * t) ** 2)
        chord[0], chord[1], chord[2] = speed_mps * t / ln, length_m / ln, 0.0
        pendant_modes_step(a, rates, chord, ln, 0.0, tension_N, kg_m, h)
        pendant_shape(a, rates, chord, ln, shape)
        out[k, 0], out[k, 1], out[k, 2] = t, math.atan2(-shape[2], -shape[3]), shape[0]


def test_a_pendant_side_pulled_from_rest_converges_to_the_travelling_kink_of_the_wave_equation():
    """d'Alembert: a taut string (tension T, density rho) whose end is pulled sideways at V from
    rest leaves that end at atan(V / c), c = sqrt(T / rho), straight to a kink running to the fixed
    end at c, until the kink's reflection comes back at 2L / c; the rope then is longer than its chord
    by sqrt((V t)^2 + (c t)^2) + L - c t - sqrt(L^2 + (V t)^2) (t < L / c)."""
    length, speed, tension, kg_m, h = 20.0, 20.0, 3.0e5, 5.54, 2.5e-4
    c = math.sqrt(tension / kg_m)
    n = int(2.0 * length / c / h)
    angle_err, length_err = {}, {}
    for modes in (4, PENDANT_MODES, 16, 64):
        out = np.zeros((n, 3))
        _pull_side(modes, length, speed, tension, kg_m, h, out)
        t = out[:, 0]
        ring = (t > 0.3 * length / c) & (t < 1.7 * length / c)  # clear of the kink at either end
        before = (t > 0.3 * length / c) & (t < 0.95 * length / c)
        extra = np.hypot(speed * t, c * t) + length - c * t - np.hypot(length, speed * t)
        angle_err[modes] = np.abs(out[ring, 1] / math.atan(speed / c) - 1.0).max()
        length_err[modes] = np.abs(out[before, 2] / extra[before] - 1.0).max()
    assert angle_err[4] > angle_err[PENDANT_MODES] > angle_err[16] > angle_err[64]
    assert length_err[4] > length_err[PENDANT_MODES] > length_err[16] > length_err[64]
    assert angle_err[64] < 0.02 and length_err[64] < 0.02  # measured 1.4 %, 0.8 %
    assert angle_err[PENDANT_MODES] < 0.08                  # measured 7.1 %


def test_the_struck_strings_strain_solves_smiths_relation_and_its_small_strain_limit():
    m = _model()
    c = math.sqrt(m.pendant_ea_N / m.pendant_kg_m)
    for speed in (1.0, 30.0, 60.0, 90.0):
        tension, sin_a, kink = smith_impact(speed, m.pendant_ea_N, m.pendant_kg_m)
        e = tension / m.pendant_ea_N
        assert c * math.sqrt(e * (2.0 * math.sqrt(e * (1.0 + e)) - e)) == pytest.approx(speed, rel=1e-12)
        assert kink == pytest.approx(c * (math.sqrt(e * (1.0 + e)) - e), rel=1e-12)
        assert sin_a == pytest.approx(speed / math.hypot(speed, kink), rel=1e-12)
    e_slow = smith_impact(1.0, m.pendant_ea_N, m.pendant_kg_m)[0] / m.pendant_ea_N
    assert e_slow == pytest.approx((1.0 / (c * math.sqrt(2.0))) ** (4.0 / 3.0), rel=0.01)


def test_a_caught_pendant_pulls_as_a_struck_string_until_its_modes_hold_the_kink():
    """Caught centred at 60 m/s, each side pulls the throat at once with Smith's tension along the
    rope turned back from the throat's motion (the pull 2 T sin a against it), where the modes alone
    ramp up from nothing; once the kink has run a side's shortest mode's half wavelength the pull is
    the modes' alone."""
    m, pos, vel = _throat_path(200, 60.0, 0.0, 0.0)
    st, forces, _, _ = _run(m, pos, vel)
    first = int(np.argmax(np.linalg.norm(forces, axis=1) > 0.0))
    expect = np.zeros(3)
    for side in (-1.0, 1.0):  # the throat is up to a frame's travel past the wire: the chords lean aft
        chord = pos[first] - np.array([WIRE_X_M, side * m.half_span_m, m.sheave_z_m])
        chord /= np.linalg.norm(chord)
        across = vel[first] - (vel[first] @ chord) * chord
        tension, sin_a, kink = smith_impact(np.linalg.norm(across), m.pendant_ea_N, m.pendant_kg_m)
        expect -= tension * (math.sqrt(1.0 - sin_a ** 2) * chord + sin_a * across / np.linalg.norm(across))
    np.testing.assert_allclose(forces[first], expect, rtol=1e-9, atol=1e-9 * np.linalg.norm(expect))
    tension, sin_a, kink = smith_impact(60.0, m.pendant_ea_N, m.pendant_kg_m)
    assert forces[first, 0] == pytest.approx(-2.0 * tension * sin_a, rel=0.01)
    assert np.all(st.pickup == 0.0)  # 200 ms: long handed over
    handover = int(math.ceil(st.rest[0] / (PENDANT_MODES * kink) / FRAME_S))
    st, forces, _, _ = _run(m, pos[:first + handover + 2], vel[:first + handover + 2])
    assert np.all(st.pickup == 0.0)
    np.testing.assert_allclose(forces[-1], st.tension[0] * st.work[0, 2:5] + st.tension[1] * st.work[1, 2:5],
                               rtol=1e-12)
    st, forces, _, _ = _run(m, pos[:first + handover - 2], vel[:first + handover - 2])
    assert np.all(st.pickup > 0.0)


def _lowest_rope(m, st, throat_z_m):
    """How far below its rest height [m] the lower of the two sides' ropes sags (chord and modes)."""
    sigma = np.linspace(0.0, 1.0, 129)
    shape = np.sin(np.outer(np.arange(1, PENDANT_MODES + 1) * np.pi, sigma))
    return max(float(np.max(sigma * (throat_z_m - m.sheave_z_m) + st.modes[s, :, 2] @ shape)) for s in range(2))


@pytest.mark.parametrize("supports", [True, False])
def test_the_wire_supports_hold_the_pendant_up_when_the_throat_comes_back_down(supports):
    """Caught at 55 m/s, the throat lifts the pendant 0.5 m in 0.1 s and puts it back at its rest
    height by 0.2 s (the upswing after a catch, as on the held-out landings): the rope's waves swing on
    below the rest height, where the full-order pendant rests on its wire supports. With the supports
    the lowest point stays within 8 cm of the rest height (measured 6.6 cm: the configured 1e5 N/m a
    node every 0.5 m, the rope 6.8 cm above the deck) and over the next 0.1 s the rope pulls the throat
    up (12 kN); without them it swung 0.34 m below (0.27 m into the deck) and pulled it down (14 kN)."""
    m, pos, vel = _throat_path(400, 55.0, 20.0, 0.0)
    if not supports:
        m = m._replace(support_N_m2=0.0)
    t = np.arange(400) * FRAME_S
    lift = np.where(t < 0.2, 0.5 * np.sin(np.pi * t / 0.2), 0.0)
    pos[:, 2] -= lift
    vel[:, 2] = -np.gradient(lift, FRAME_S)
    st = new_lumped_state(m)
    depth, force = np.zeros(400), np.zeros((400, 3))
    for k in range(400):
        if np.isnan(st.wire_x[0]) and pos[k, 0] > WIRE_X_M:
            lumped_engage(m, st, WIRE_X_M, pos[k])
        lumped_arrest_step(m, st, pos[k], vel[k], FRAME_S, force[k])
        depth[k] = _lowest_rope(m, st, pos[k, 2])
    after = t >= 0.2
    down = (t >= 0.2) & (t < 0.3)
    if supports:
        assert depth.max() < 0.08
        assert force[down, 2].mean() < 0.0  # up (z down)
    else:
        assert depth[after].max() > 0.3
        assert force[down, 2].mean() > 0.0


def test_lumped_stepping_allocates_nothing_in_steady_state():
    def allocations(n):
        m, pos, vel = _throat_path(n, 60.0, 25.0, 2.0)
        st = new_lumped_state(m)
        out = (np.zeros((n, 3)), np.zeros(n), np.zeros(n))
        before = rtsys.get_allocation_stats()
        _drive(m, st, pos, vel, FRAME_S, *out)
        return rtsys.get_allocation_stats().alloc - before.alloc

    allocations(10)  # compile
    assert allocations(3000) == allocations(10)


def _touchdown_pose(t: float, pitch_deg: float = 2.0, sink_mps: float = 3.0):
    """A prescribed touchdown: 60 m/s along the deck, pitched pitch_deg and rolled 1.5 deg, sinking at
    sink_mps and flaring to level over 0.3 s, the left main wheel 5 cm above the deck at t = 0 (at
    2 deg of pitch)."""
    from fullorder.arrest import BodyState

    r = Rotation.from_euler("ZYX", [0.0, pitch_deg, 1.5], degrees=True).as_matrix()
    tf = min(t, 0.3)
    z = sink_mps * (tf - tf * tf / 0.6)
    vz = sink_mps * max(0.0, 1.0 - t / 0.3)
    return BodyState(np.array([60.0 * t, 0.0, -2.05 + z]), np.array([60.0, 0.0, vz]), r, np.zeros(3))


@pytest.mark.parametrize("pitch_deg, sink_mps, loads", [(2.0, 3.0, "nose 19 kN, mains 63 and 92 kN"),
                                                        (-1.0, 4.5, "nose 397 kN, mains 195 and 446 kN")])
def test_the_lumped_gears_are_the_full_order_gears_on_a_prescribed_touchdown(pitch_deg, sink_mps, loads):
    """The same airframe path through the full-order gears-only model (Newmark, 0.2 ms) and the
    lumped gears (1 ms frames, one substep): every gear's peak tire load and stroke agree to 2 %, the
    spin-up (longitudinal) force to 5 % (measured: up to 1.1 % and 4.5 %, the Euler step's
    first-order error; 0.2 % and 1 % at 0.25 ms substeps). Hard and nose down, the nose wheel's
    friction slope over its tread mass is too stiff for an explicit step of 1 ms (mu F_n h / (v_s m)
    = 9 against a limit of 2): the slip chattered and the peak longitudinal force was 8 times the
    full-order one."""
    from fullorder.arrest import COL, GEAR_NAMES, ArrestRun
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.landing_gear import LOADS, lumped_gears_run, lumped_landing_gears, new_gear_state

    def pose(t):
        return _touchdown_pose(t, pitch_deg, sink_mps)

    cfg = load_config().with_value("scenario", "arrest.time_limit_s", 0.4)
    setup = arrest_setup(cfg)
    fom = ArrestRun(setup, pose(0.0), airframe=lambda t, dt, w: pose(t + dt), parts=GEAR_NAMES).run()
    frames = np.arange(0.0, 0.4, FRAME_S)
    xs, rs = np.zeros((frames.size, 13)), np.zeros((frames.size, 3, 3))
    for k, t in enumerate(frames):
        p = pose(t)
        q = Rotation.from_matrix(p.attitude).as_quat()  # scalar last
        xs[k, :3], xs[k, 3:6], xs[k, 6], xs[k, 7:10] = p.position, p.velocity, q[3], q[:3]
        rs[k] = p.attitude
    m = lumped_landing_gears(setup)
    wrenches, loads_ = np.zeros((frames.size, 3, 6)), np.zeros((frames.size, 3, len(LOADS)))
    lumped_gears_run(m, new_gear_state(), xs, rs, FRAME_S, wrenches, loads_)
    for g, name in enumerate(GEAR_NAMES):
        ref = fom.log[:, COL[f"{name}_tire_N"]].max()
        assert ref > 1.5e4, (name, loads)  # every gear took load
        assert loads_[:, g, 0].max() == pytest.approx(ref, rel=0.02), name
        assert loads_[:, g, 3].max() == pytest.approx(fom.log[:, COL[f"{name}_stroke_m"]].max(), rel=0.02), name
        spin_up = np.abs(fom.log[:, COL[f"{name}_tire_long_N"]]).max()
        assert np.abs(loads_[:, g, 1]).max() == pytest.approx(spin_up, rel=0.05), name


def test_the_lumped_gears_substep_is_split_where_their_stiffest_spring_needs_it():
    """stable_substep_s is symplectic Euler's limit 2 (sqrt(1 + zeta^2) - zeta) / omega of the
    stiffest spring (the nose strut's lateral spring: 1.23 ms); four times as stiff, the 1 ms frame
    is stepped in two."""
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.landing_gear import lumped_landing_gears, stable_substep_s

    cfg = load_config()
    lg = cfg.landing_gear
    omega = np.sqrt(lg["strut"]["lateral_stiffness_N_m"] / lg["nose"]["unsprung_mass_kg"])
    zeta = lg["strut"]["lateral_damping_N_s_m"] / (2.0 * lg["nose"]["unsprung_mass_kg"] * omega)
    assert stable_substep_s(lg) == pytest.approx(2.0 * (np.hypot(1.0, zeta) - zeta) / omega, rel=1e-12)
    assert lumped_landing_gears(arrest_setup(cfg)).substep_s == FRAME_S
    stiff = cfg.with_value("landing_gear", "strut.lateral_stiffness_N_m", 4.0 * lg["strut"]["lateral_stiffness_N_m"])
    assert lumped_landing_gears(arrest_setup(stiff)).substep_s == FRAME_S / 2


def _hook_frames(m, st, pull, n, x=None):
    """n frames of the hook on an airframe at rest, level, 3 m above the deck, under a steady pull."""
    from rom.lumped.hook import lumped_hook_step

    if x is None:
        x = np.zeros(13)
        x[2], x[6] = -3.0, 1.0
    for _ in range(n):
        lumped_hook_step(m, st, x, np.eye(3), pull, FRAME_S)
    return x


def test_a_hook_in_the_air_rests_on_its_stop_and_a_pulled_hook_lines_up_with_its_pull():
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.hook import lumped_hook, new_hook_state

    m = lumped_hook(arrest_setup(load_config()))
    st = new_hook_state(m)
    _hook_frames(m, st, np.zeros(3), 2000)
    # Hold-down preload and weight against the stop: a deflection of (preload + weight moment) / stop.
    weight = m.first_moment_kg_m * m.gravity_mps2 * np.cos(m.deployed_rad)
    assert st.angle[0] - m.deployed_rad == pytest.approx((m.hold_preload_N_m + weight) / m.stop_stiffness_N_m_rad,
                                                        rel=0.02)
    assert abs(st.angle[1]) < 1e-6
    # 200 kN aft and 10 deg down: the hook swings up into the pull's line, short of it by the
    # hold-down's and the weight's moment over the pull's lever.
    angle = np.radians(10.0)
    pull = 2.0e5 * np.array([-np.cos(angle), 0.0, np.sin(angle)])
    _hook_frames(m, st, pull, 3000)
    assert st.angle[0] == pytest.approx(angle, abs=0.02)
    lever = 2.0e5 * m.throat_m
    hold = m.hold_preload_N_m + m.hold_stiffness_N_m_rad * (m.deployed_rad - st.angle[0])
    c, s = np.cos(st.angle[0]), np.sin(st.angle[0])
    balance = m.throat_m * (s * pull[0] + c * pull[2]) + m.first_moment_kg_m * m.gravity_mps2 * c + hold
    assert abs(balance) < 1e-3 * lever
    # The airframe gets the pull and the hook's weight at the pivot and the hold-down's reaction: no
    # other moment (the hook at rest).
    w, arm = st.wrench, m.pivot_b
    through = pull + np.array([0.0, 0.0, m.mass_kg * m.gravity_mps2])
    np.testing.assert_allclose(w[:3], through, rtol=1e-9)
    np.testing.assert_allclose(w[3:], np.cross(arm, through) - np.array([0.0, hold, 0.0]), rtol=0, atol=1e-6 * lever)


def test_the_pivot_passes_on_the_deck_impulse_less_the_hooks_swing_momentum():
    """An airframe sinking at 3 m/s with its hook down: the deck strikes the point up, the hook swings
    up, and what the airframe gets through the pivot is the deck's impulse and the hook's weight less
    the rate of the hook's momentum (the airframe carries the hook): to the step, the two bodies'
    momentum changes by the external impulses only. The deck's vertical impulse J and its friction
    (mu J aft) at the point swing the hook up by J L (cos theta + mu sin theta) / I, and its centre of
    mass takes J L cos(theta) (cos theta + mu sin theta) (first moment) / I of it upward: 1.23 J at the
    deployed angle, so the pivot pushes the airframe down (measured: by 0.15 J, the hold-down's damper
    holding some of the swing back), where a hook passing on the deck's force pushed it up by J."""
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.hook import lumped_hook, new_hook_state

    m = lumped_hook(arrest_setup(load_config()))
    st = new_hook_state(m)
    x = np.zeros(13)
    x[6], x[3], x[5] = 1.0, 60.0, 3.0
    c, s = np.cos(m.deployed_rad), np.sin(m.deployed_rad)
    x[2] = -(m.pivot_b[2] + m.point_m * s) - 0.01  # the point 10 mm above the deck
    n = 40
    force, deck_z, momentum_z = np.zeros((n, 3)), np.zeros(n), np.zeros(n + 1)
    momentum_z[0] = m.first_moment_kg_m * c * st.angle[1]
    for k in range(n):
        lumped_hook_step(m, st, x, np.eye(3), np.zeros(3), FRAME_S)
        force[k], deck_z[k] = st.wrench[:3], -st.deck_N[0]
        th, om = st.angle[0], st.angle[1]
        momentum_z[k + 1] = m.first_moment_kg_m * np.cos(th) * om
        x[2] += x[5] * FRAME_S
    struck = np.flatnonzero(deck_z < 0.0)
    assert struck.size > 0
    strike = slice(struck[0], struck[0] + np.argmax(deck_z[struck[0]:] == 0.0))
    j_N_s = -deck_z[strike].sum() * FRAME_S
    assert j_N_s > 100.0  # the strike: up on the point
    weight_N = m.mass_kg * m.gravity_mps2
    # The two bodies' vertical momentum: the airframe's impulse = the deck's + the weight's - the hook's change.
    balance = (deck_z + weight_N) * FRAME_S - np.diff(momentum_z)
    np.testing.assert_allclose(force[:, 2] * FRAME_S, balance, rtol=0, atol=1e-9 * j_N_s)
    passed = force[strike, 2].sum() * FRAME_S - weight_N * FRAME_S * (strike.stop - strike.start)
    swing_share = m.first_moment_kg_m * m.point_m * c * (c + m.deck_friction * s) / m.inertia_kg_m2
    assert swing_share == pytest.approx(1.23, abs=0.01)
    assert 0.05 * j_N_s < passed < (swing_share - 1.0) * j_N_s  # down (z down), less than the rigid strike's share


def test_a_hook_pulled_sideways_swings_into_its_pull_and_rings_at_its_pendulum_frequency():
    """Beyond the yoke the shank swings on its lateral hinge: under a steady pull 15 deg to starboard
    it settles where the pull's moment about the hinge balances the centring spring and the weight,
    and, nudged, rings at sqrt(stiffness / inertia) about the hinge (damped by the centring damper)."""
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.hook import hook_throat, lumped_hook, new_hook_state

    m = lumped_hook(arrest_setup(load_config()))
    st = new_hook_state(m)
    el, az = np.radians(10.0), np.radians(15.0)
    pull = 2.0e5 * np.array([-np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    _hook_frames(m, st, pull, 3000)
    th, psi = st.angle[0], st.angle[2]
    c, s = np.cos(th), np.sin(th)
    arm, g = m.throat_m - m.yoke_m, m.gravity_mps2
    p_h = -c * pull[0] + s * pull[2]  # the pull along the unswung hook
    moment = arm * (pull[1] * np.cos(psi) - p_h * np.sin(psi)) - m.swing_first_moment_kg_m * s * g * np.sin(psi)
    assert psi > np.radians(10.0)
    assert moment == pytest.approx(m.centring_N_m_rad * psi, abs=1e-6 * arm * 2.0e5)
    # The throat on the pull's line from the hinge, off the body's x-z plane.
    hook_throat(m, st, _hook_frames(m, st, pull, 0), np.eye(3))
    lateral = st.throat[1] - m.pivot_b[1]
    assert lateral == pytest.approx(arm * np.sin(psi), rel=1e-9)
    stiffness = arm * (pull[1] * np.sin(psi) + p_h * np.cos(psi)) + m.swing_first_moment_kg_m * s * g * np.cos(psi) \
        + m.centring_N_m_rad
    omega = np.sqrt(stiffness / m.swing_inertia_kg_m2)
    zeta = m.centring_damping_N_m_s / (2.0 * m.swing_inertia_kg_m2 * omega)
    st.angle[3] += 0.05
    swing = np.zeros(600)
    for k in range(swing.size):
        _hook_frames(m, st, pull, 1)
        swing[k] = st.angle[2] - psi
    up = np.flatnonzero((swing[:-1] < 0.0) & (swing[1:] >= 0.0))
    t_up = (up + swing[up] / (swing[up] - swing[up + 1])) * FRAME_S
    period = np.mean(np.diff(t_up))
    assert len(up) >= 4
    assert 2.0 * np.pi / period == pytest.approx(omega * np.sqrt(1.0 - zeta ** 2), rel=0.02)


# A hook run of the training sweep's kind: the full-order hook alone on a prescribed airframe path.
HOOK_RUN = {"clearance_m": 0.29, "compression_m": 0.3, "drift_mps": -0.3, "heave_amp_m": 0.05,
            "heave_period_s": 0.52, "off_centre_m": 5.2, "path_seed": 828786, "pitch_deg": 5.8, "roll_deg": 4.4,
            "runout_m": 67.5, "runout_shape": 2.2, "runout_start_s": 0.33, "sink_rate_mps": 1.16,
            "speed_mps": 62.0, "throat_force_azimuth_deg": 14.1, "throat_force_elevation_deg": 29.4,
            "throat_force_kN": 896.0, "throat_force_on_s": 0.18, "throat_force_rise_s": 0.44, "wire": 3,
            "wobble_deg": 1.84, "yaw_deg": -4.9}


def _hook_on_a_full_order_path(cond: dict) -> dict:
    """The full-order hook alone for 0.8 s on the prescribed airframe path and pull of cond, and the
    lumped hook on the same path under the same pull (frame by frame): times, the full-order
    diagnostics and wrench, the lumped swing, wrench and stress."""
    from hil.datagen.cases import run_case
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.hook import hook_throat, lumped_hook, new_hook_state

    settings = {"time_limit_s": 0.8, "sample_interval_s": FRAME_S, "snapshot_interval_s": 0.01,
                "touchdown_lead_m": 4.0}
    cfg = load_config()
    res = run_case(cfg, {"run_id": "hook-test", "kind": "hook", "conditions": cond}, settings)
    assert res["status"] == "done", res.get("error")
    rec = res["record"]["arrays"]  # name: array, or (array, its columns)
    t, (x, _), (pull, _), (wrench, _) = (rec["t_s"], rec["airframe/state"], rec["interface/hook/throat_force"],
                                         rec["interface/hook/wrench"])
    diag, columns = rec["diagnostics"]
    r = Rotation.from_quat(np.column_stack([x[:, 7:10], x[:, 6]])).as_matrix()
    m = lumped_hook(arrest_setup(cfg))
    st = new_hook_state(m)
    swing, lumped, stress = np.zeros(t.size), np.zeros((t.size, 6)), np.zeros(t.size)
    for k in range(1, t.size):
        xk, rk, pk = np.ascontiguousarray(x[k - 1]), np.ascontiguousarray(r[k - 1]), np.ascontiguousarray(pull[k])
        hook_throat(m, st, xk, rk)
        lumped_hook_step(m, st, xk, rk, pk, t[k] - t[k - 1])
        swing[k], lumped[k], stress[k] = st.angle[2], st.wrench, lumped_hook_stress_Pa(m, st)
    column = {c: diag[:, i] for i, c in enumerate(columns)}
    return {"t": t, "fom": column, "fom_wrench": wrench, "swing": swing, "wrench": lumped, "stress_Pa": stress}


def _stress_10hz_MPa(stress_Pa: np.ndarray) -> np.ndarray:
    from fullorder.arrest import ACCEL_CUTOFF_HZ, lowpass

    return lowpass(stress_Pa, FRAME_S, ACCEL_CUTOFF_HZ) / 1e6


def test_the_lumped_hooks_swing_and_stress_follow_the_full_order_hook_on_a_prescribed_pull():
    """The full-order hook alone on a prescribed airframe path under a pull ramped to 900 kN 14 deg to
    starboard, and the lumped hook on the same path under the same pull: the same swing about the
    yoke's hinge (the full-order log's hook_yaw_rad turns toward body -y), the same yaw and roll
    moments on the airframe, and the full-order hook's stress (10 Hz) from the full-order beams
    under the lumped hook's loads (the legs share the swung shank's lateral pull, 790 and 117 kN)."""
    run = _hook_on_a_full_order_path(HOOK_RUN)
    t, swing, lumped, wrench = run["t"], run["swing"], run["wrench"], run["fom_wrench"]
    fom_swing = -run["fom"]["hook_yaw_rad"]
    pulled = t > HOOK_RUN["throat_force_on_s"] + 0.1
    assert np.degrees(fom_swing[pulled]).max() > 8.0
    assert np.degrees(np.abs(swing - fom_swing)[pulled]).max() < 0.6
    for i in (3, 5):  # roll and yaw
        assert np.trapezoid(lumped[pulled, i], t[pulled]) == pytest.approx(
            np.trapezoid(wrench[pulled, i], t[pulled]), rel=0.02)
    fom, rom = _stress_10hz_MPa(run["fom"]["hook_stress_Pa"]), _stress_10hz_MPa(run["stress_Pa"])
    assert fom.max() > 400.0
    assert rom.max() == pytest.approx(fom.max(), rel=0.02)
    heavy = t > HOOK_RUN["throat_force_on_s"] + 0.2  # 450 kN and more
    assert np.abs(rom - fom)[heavy].max() < 0.05 * fom.max()


def test_the_lumped_hooks_stress_follows_the_full_order_hook_through_its_upswing():
    """A 150 kN pull nearly along the deck, rising in 30 ms, swings the hook up by 47 deg in 0.1 s (the
    upswing after a catch): its hold-down damper's moment bends the Y-frame's legs at the lugs, where
    the full-order hook's stress peaks (650 MPa; the paper's high-stress area in the Y-frame during the
    upswing). The lumped hook on the same path and pull swings the same way and gives that stress
    from the full-order beams under its loads and its swing's d'Alembert inertia: its 10 Hz peak
    within 3 %, its history within 6 % of that peak."""
    cond = dict(HOOK_RUN, throat_force_kN=150.0, throat_force_elevation_deg=5.0, throat_force_azimuth_deg=0.0,
                throat_force_rise_s=0.03)
    run = _hook_on_a_full_order_path(cond)
    t, pitch = run["t"], run["fom"]["hook_pitch_rad"]
    assert pitch.min() < -0.8
    fom, rom = _stress_10hz_MPa(run["fom"]["hook_stress_Pa"]), _stress_10hz_MPa(run["stress_Pa"])
    assert fom.max() > 600.0
    assert rom.max() == pytest.approx(fom.max(), rel=0.03)
    pulled = t > cond["throat_force_on_s"]
    assert np.abs(rom - fom)[pulled].max() < 0.06 * fom.max()
    # What the airframe gets: the full-order hook's force and pitching moment, window by window, in
    # the air (its weight and the hold-down's moment) and through the upswing (the pull less the
    # swinging hook's d'Alembert force). Measured: once pulled, the force within 0.5 % and the pitching
    # moment within 2.1 %; in the air 6.5 % and 23 % (1.41 against 1.83 kN m s, the full-order hook
    # settling on its stop). A hook passing on the pull alone: 22 % and 27 % off in pitch, nothing in the air.
    lumped, wrench = run["wrench"], run["fom_wrench"]
    for lo, hi in ((0.0, 0.1), (0.18, 0.3), (0.3, 0.5), (0.5, 0.8)):
        w = (t >= lo) & (t < hi)
        rom_J, fom_J = np.trapezoid(lumped[w], t[w], axis=0), np.trapezoid(wrench[w], t[w], axis=0)
        tol = (0.1, 0.3) if lo == 0.0 else (0.02, 0.03)
        assert np.linalg.norm(rom_J[:3] - fom_J[:3]) < tol[0] * np.linalg.norm(fom_J[:3]), (lo, rom_J, fom_J)
        assert rom_J[4] == pytest.approx(fom_J[4], rel=tol[1]), (lo, rom_J[4], fom_J[4])


@njit
def _hook_frames_and_stress(m, st, x, r, pull, n, out):
    for k in range(n):
        lumped_hook_step(m, st, x, r, pull, FRAME_S)
        out[k % out.size] = lumped_hook_stress_Pa(m, st)


def test_the_lumped_hook_and_its_stress_allocate_nothing_in_steady_state():
    """The hook pulled aft with its point on the deck, stepped and its stress taken every frame."""
    from hil.scenario.arrest import arrest_setup
    from rom.lumped.hook import lumped_hook, new_hook_state

    m = lumped_hook(arrest_setup(load_config()))
    x = np.zeros(13)
    x[2], x[3], x[6] = -2.1, 60.0, 1.0
    pull, out = np.array([-2.0e5, 1.0e4, 2.0e4]), np.zeros(8)

    def allocations(n):
        st = new_hook_state(m)
        before = rtsys.get_allocation_stats()
        _hook_frames_and_stress(m, st, x, np.eye(3), pull, n, out)
        return rtsys.get_allocation_stats().alloc - before.alloc

    allocations(10)  # compile
    assert allocations(3000) == allocations(10)
    assert np.all(out > 0.0)


def test_the_lumped_gear_moves_the_full_order_gears_mass_with_the_pendant_on_its_sheave_node():
    """The lumped nodes and crosshead carry the full-order arresting gear's whole mass (its nodes'
    translational masses summed), each pendant side's on its sheave node: axially the side moves
    along its rope with the rope fed in over the sheave."""
    from fullorder.components.arresting_gear import add_arresting_gear
    from fullorder.model import ModelBuilder

    gear = load_config().arresting_gear
    b = ModelBuilder()
    add_arresting_gear(b, gear, 0.0, 0.0)
    model = b.build()
    fom_kg = sum(model.mass[d[0]] for d in model.dof if d[0] >= 0)
    m = _model()
    assert 2.0 * m.mass.sum() + m.crosshead_kg == pytest.approx(fom_kg, rel=1e-12)
    p = gear["pendant"]
    side_kg = p["linear_density_kg_m"] * (0.5 * p["sheave_span_m"] - p["terminal_gap_m"])
    assert m.mass[0] > side_kg + p["terminal_mass_kg"]


def test_the_lumped_purchase_line_has_the_full_order_lines_nodes():
    """Each side's lumped purchase-cable nodes sit where the full-order builder puts that side's
    below-deck line (fullorder/components/arresting_gear.py), so the two lines are equally long."""
    from fullorder.components.arresting_gear import add_arresting_gear
    from fullorder.model import ModelBuilder

    gear = load_config().arresting_gear
    b = ModelBuilder()
    parts = add_arresting_gear(b, gear, 0.0, 0.0)
    model = b.build()
    rest = _model().line_rest_m
    for cable in parts.sheave_cables:
        first = model.sheave_cables.nodes[cable, 1]  # the line's node below the sheave
        line = model.x0[first:first + rest.size, 0] - model.x0[first, 0]
        np.testing.assert_allclose(line, rest, atol=1e-12)
    assert rest[-1] == pytest.approx(gear["purchase_cable"]["below_deck_length_m"])
