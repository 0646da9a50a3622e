"""The arrested-landing elements and components against analytic results: oleo strut statics
(polytropic gas law), tire static deflection and spin-up, torsion-spring hinge frequency, payout over
a sheave, and the arresting engine's constant runout."""

import math

import numpy as np
import pytest

from fullorder.components.arresting_gear import point_mass_runout, valve_area
from fullorder.integrators.generalized_alpha import static
from fullorder.model import ModelBuilder, new_state
from fullorder.solver import Solver
from hil.config import load_config

G = 9.80665


def _fixed_body(b, xyz=(0.0, 0.0, 0.0)):
    body = b.add_node(xyz, 6)
    b.add_rigid_body(body, 1000.0, np.eye(3) * 100.0)
    b.fix(body, range(6))
    return body


def _settle_dynamic(model, st, dt, steps):
    """Let a damped model come to rest (for models a static solve cannot take: free spin dofs)."""
    s = Solver(model, dt)
    s.start(st)
    for _ in range(steps):
        s.step(st)


def _settle(model, st):
    """Static equilibrium under the model's loads and gravity."""
    s = Solver(model, 1.0, static(), max_iter=50)
    s.start(st)
    s.step(st)
    st.v[:] = 0.0
    st.a[:] = 0.0


def test_strut_static_stroke_follows_the_polytropic_gas_law():
    """The axle's weight pushes it up into the strut (gravity toward the strut top)."""
    m, p0, h0, n = 3000.0, 1.0e4, 0.6, 1.1
    b = ModelBuilder(gravity=(0.0, 0.0, -G))
    body = _fixed_body(b)
    axle = b.add_node((0.0, 0.0, 1.0), 3, m)
    b.add_strut(body, axle, (0.0, 0.0, 0.2), 0.5, p0, h0, n, [0.0, 0.5], [2.0e4, 2.0e4], seal_friction=0.0)
    model = b.build()
    st = new_state(model)
    _settle(model, st)
    s_expected = h0 * (1.0 - (p0 / (m * G)) ** (1.0 / n))
    assert st.strut_out[0, 0] == pytest.approx(s_expected, rel=1e-4)
    assert st.strut_out[0, 3] == pytest.approx(m * G, rel=1e-4)  # gas force carries the weight


def test_strut_drop_dissipates_in_the_oil_and_conserves_energy():
    b = ModelBuilder(gravity=(0.0, 0.0, -G))
    body = _fixed_body(b)
    axle = b.add_node((0.0, 0.0, 1.0), 3, 2000.0)
    b.add_strut(body, axle, (0.0, 0.0, 0.2), 0.5, 1.0e4, 0.6, 1.1, [0.0, 0.5], [4.0e3, 8.0e3], seal_friction=300.0,
                bearing_friction=0.05, rebound_ratio=8.0)
    model = b.build()
    st = new_state(model)
    st.v[model.dof[axle, 2]] = -3.0  # the axle pushed into the strut at 3 m/s
    s = Solver(model, 5e-4)
    s.start(st)
    e0 = st.energy.copy()
    peak_oil = 0.0
    for _ in range(2000):
        s.step(st)
        peak_oil = max(peak_oil, st.strut_out[0, 4])
    k, u, d, w = st.energy
    assert d > 0.5 * 0.5 * 2000.0 * 9.0  # most of the impact energy went into the oil and seals
    assert abs((k + u + d) - (e0[0] + e0[1] + w)) < 1e-3 * (e0[0] + w)
    assert peak_oil > 0.0


def test_tire_static_deflection_matches_its_table():
    m = 5000.0
    b = ModelBuilder(gravity=(0.0, 0.0, G))
    axle = b.add_node((0.0, 0.0, -0.4), 3, m)
    b.fix(axle, (0, 1))
    b.add_tire(axle, 0.4, 2.0, [0.0, 0.05, 0.1], [0.0, 3.0e4, 1.0e5], damping=6.0e4)
    model = b.build()
    st = new_state(model)
    _settle_dynamic(model, st, 2e-3, 4000)
    w = m * G
    assert st.tire_out[0, 0] == pytest.approx(w, rel=1e-6)
    assert st.tire_out[0, 3] == pytest.approx(np.interp(w, [0.0, 3.0e4, 1.0e5], [0.0, 0.05, 0.1]), rel=1e-6)


def test_tire_spins_up_in_the_time_coulomb_friction_gives():
    """A wheel touching down without spin: mu N decelerates the axle and spins the wheel until the
    tread rolls, t = v0 / (mu N (1/m + R^2/I)); afterwards it rolls without slipping."""
    m, radius, inertia, mu, v0 = 200.0, 0.4, 4.0, 0.6, 30.0
    b = ModelBuilder(gravity=(0.0, 0.0, G))
    axle = b.add_node((0.0, 0.0, -radius + 0.01), 3, m)
    b.fix(axle, (1,))
    b.add_tire(axle, radius, inertia, [0.0, 0.01, 0.1], [0.0, 1e4, 1.0e6], damping=5e3, friction=mu, slip_velocity=0.02)
    model = b.build()
    st = new_state(model)
    _settle_dynamic(model, st, 1e-3, 1000)  # resting on the deck
    st.v[model.dof[axle, 0]] = v0
    spin = model.tires.nodes[0, 1]
    s = Solver(model, 1e-4)
    s.start(st)
    t0 = st.t[0]
    normal = m * G
    t_expected = v0 / (mu * normal * (1.0 / m + radius ** 2 / inertia))
    slip, t = [], []
    for _ in range(int(1.5 * t_expected / 1e-4)):
        s.step(st)
        slip.append(st.v[model.dof[axle, 0]] - st.v[model.dof[spin, 0]])
        t.append(st.t[0] - t0)
    slip = np.array(slip)
    t_rolling = t[int(np.argmax(slip < 0.05))]
    assert t_rolling == pytest.approx(t_expected, rel=0.03)
    v_end = st.v[model.dof[axle, 0]]
    assert v_end == pytest.approx(v0 / (1.0 + inertia / (m * radius ** 2)), rel=0.01)  # then it rolls on


def test_torsion_spring_hinge_oscillates_at_sqrt_k_over_j():
    k_t, j = 2.0e4, 50.0
    b = ModelBuilder()
    body = _fixed_body(b)
    arm = b.add_node((0.0, 0.0, 0.0), 6)
    b.add_rigid_body(arm, 1.0, np.diag([j, j, j]))
    b.add_joint(body, arm, 1e9, axis=(0.0, 1.0, 0.0), axis_stiffness=1e9)
    b.add_torsion_spring(body, arm, (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), [-1.0, 1.0], [-k_t, k_t])
    model = b.build()
    st = new_state(model)
    st.v[model.dof[arm, 4]] = 0.05
    s = Solver(model, 1e-4)
    s.start(st)
    ang = []
    for _ in range(10000):
        s.step(st)
        ang.append(st.torsion_out[0, 0])
    ang = np.array(ang)
    ups = np.flatnonzero((ang[:-1] < 0.0) & (ang[1:] >= 0.0))
    period = np.mean(np.diff(ups)) * 1e-4
    assert period == pytest.approx(2 * math.pi * math.sqrt(j / k_t), rel=2e-3)


def test_sheave_cable_pays_out_and_stretches_like_a_rope_over_a_pulley():
    """A mass hanging from a rope led over a fixed sheave to an anchored line node: it hangs by the
    rope's stretch m g L0 / EA; freed, the line node pays out exactly what the mass descends."""
    m, ea = 100.0, 1.0e6
    b = ModelBuilder(gravity=(0.0, 0.0, G))
    mass = b.add_node((0.0, 0.0, 2.0), 3, m)
    b.fix(mass, (0, 1))
    line = b.add_node((5.0, 0.0, 0.0), 3, 1.0)
    b.fix(line, (1, 2))
    b.add_sheave_cable(mass, line, (0.0, 0.0, 0.0), (3.0, 0.0, 0.0), (1.0, 0.0, 0.0), ea, damping=5.0e4)
    b.fix(line, (0,))
    model = b.build()
    st = new_state(model)
    _settle_dynamic(model, st, 1e-3, 3000)
    l0 = 2.0 + 2.0
    assert st.u[model.dof[mass, 2]] == pytest.approx(m * G * l0 / ea, rel=1e-6)
    assert st.sheave_force[0] == pytest.approx(m * G, rel=1e-6)


def test_arresting_engine_gives_a_constant_runout_over_engaging_speeds():
    """Constant-runout valve with the weight setting matched: engaging speeds 50-70 m/s stop within
    10 % of each other (without thrust here, so short of the design runout that allows for it)."""
    gear = load_config().arresting_gear
    runouts = [point_mass_runout(gear, v, 14000.0) for v in (50.0, 60.0, 70.0)]
    assert max(runouts) / min(runouts) < 1.10, runouts


def test_valve_closes_toward_the_design_runout_and_opens_with_a_lighter_setting():
    gear = load_config().arresting_gear
    p = np.linspace(1.0, 60.0, 50)
    area = valve_area(gear, p)
    assert area[-1] == pytest.approx(gear["engine"]["min_valve_area_m2"])
    light = dict(gear, engine=dict(gear["engine"], weight_setting_kg=10000.0))
    assert np.all(valve_area(light, p[:30]) > area[:30])
