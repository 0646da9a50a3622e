"""Element verification against analytic solutions: axial and transverse wave speeds, slack cables,
penalty contact restitution, sliding friction, and the energy balance of a damped contacting cable."""

import math

import numpy as np
import pytest
import scipy.integrate

from fullorder.integrators.generalized_alpha import newmark
from fullorder.model import E_DISSIPATED, E_EXTERNAL, E_KINETIC, E_STRAIN, ModelBuilder, new_state
from fullorder.solver import Solver

EA, MU = 5.0e7, 5.5  # wire rope: N, kg/m (physics.md 1.3)


def _line(n_el, length, builder=None, **bar):
    b = builder or ModelBuilder()
    nodes = [b.add_node([length * k / n_el, 0.0, 0.0]) for k in range(n_el + 1)]
    for i, j in zip(nodes[:-1], nodes[1:]):
        b.add_bar(i, j, mass_per_length=MU, **bar)
    return b, nodes


def test_axial_wave_speed():
    """A step force at one end of a bar: the front reaches the middle at sqrt(EA/mu)."""
    length, n_el, force = 100.0, 400, 1.0e4
    b, nodes = _line(n_el, length, ea=EA)
    for k in nodes:
        b.fix(k, (1, 2))
    b.fix(nodes[0], (0,))
    b.load(nodes[-1], 0, [0.0, 1.0], [-force, -force])
    model = b.build()
    st = new_state(model)
    dt = 2e-5
    s = Solver(model, dt)
    s.start(st)
    probe = model.dof[nodes[n_el // 2], 0]
    velocities = []
    for _ in range(1200):
        s.step(st)
        velocities.append(st.v[probe])
    c = math.sqrt(EA / MU)
    v_behind = force / (MU * c)  # particle velocity behind the front
    t = dt * (1 + np.arange(len(velocities)))
    arrival = t[np.argmax(-np.asarray(velocities) > 0.5 * v_behind)]
    assert (length / 2) / arrival == pytest.approx(c, rel=0.02)


def test_taut_string_transverse_wave_speed():
    """A string under tension T: its fundamental period 2 L / sqrt(T / mu)."""
    length, n_el, tension = 20.0, 40, 2.0e4
    strain = tension / EA
    b, nodes = _line(n_el, length, ea=EA, tension_only=True, rest_length=length / n_el / (1 + strain))
    for k in nodes:
        b.fix(k, (2,))
    b.fix(nodes[0], (0, 1))
    b.fix(nodes[-1], (0, 1))
    model = b.build()
    st = new_state(model)
    for k in nodes:
        st.u[model.dof[k, 1]] = 0.01 * math.sin(math.pi * model.x0[k, 0] / length)
    dt = 1e-3
    s = Solver(model, dt)
    s.start(st)
    mid = model.dof[nodes[n_el // 2], 1]
    h, _, _ = s.run(st, 2000, record_dofs=[mid])
    y, t = h[:, 0], dt * np.arange(h.shape[0])
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = t[up] - y[up] * dt / (y[up + 1] - y[up])
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    # The string's tension is EA strain at rest plus the small stretch of the mode.
    assert 2 * length / period == pytest.approx(math.sqrt(tension / MU), rel=0.02)


def test_slack_cable_carries_no_compression():
    b = ModelBuilder()
    i = b.add_node([0.0, 0.0, 0.0])
    j = b.add_node([1.0, 0.0, 0.0], mass=1.0)
    b.add_bar(i, j, ea=EA, tension_only=True)
    b.fix(i)
    b.fix(j, (1, 2))
    model = b.build()
    st = new_state(model)
    st.v[model.dof[j, 0]] = -2.0  # node j moves toward i: the bar goes slack
    s = Solver(model, 1e-3)
    s.start(st)
    for _ in range(100):
        s.step(st)
        assert st.bar_force[0] == 0.0
    assert st.u[model.dof[j, 0]] == pytest.approx(-0.2, abs=1e-12)  # free flight, no push
    assert st.v[model.dof[j, 0]] == pytest.approx(-2.0, abs=1e-12)


def _drop(stiffness, damping, mass=10.0, v0=3.0, friction=0.0, vx=0.0):
    b = ModelBuilder()
    n = b.add_node([0.0, 0.0, -1e-9], mass=mass)  # just above the deck (z down, plane z = 0)
    b.add_plane_contact(n, stiffness, damping, friction, slip_velocity=1e-3)
    model = b.build()
    st = new_state(model)
    st.v[model.dof[n, 2]] = v0  # moving down onto the deck
    st.v[model.dof[n, 0]] = vx
    return model, st, n


def test_contact_restitution_matches_the_penalty_and_damping():
    k, c, m, v0 = 1.0e6, 4.0e4, 10.0, 3.0
    model, st, n = _drop(k, c, m, v0)
    dt = 2e-5
    s = Solver(model, dt)
    s.start(st)
    while st.t[0] < 0.05:
        s.step(st)
    restitution = -st.v[model.dof[n, 2]] / v0
    # The implied restitution: integrate the same contact law from first touch to separation.
    d0 = 1e-4

    def contact(t, y):
        spring = 0.5 * k * y[0] ** 2 / d0 if y[0] < d0 else k * (y[0] - 0.5 * d0)
        return [y[1], -max(0.0, spring + c * y[0] * y[1]) / m]

    def leave(t, y):
        return y[0]

    leave.terminal, leave.direction = True, -1
    sol = scipy.integrate.solve_ivp(contact, (0, 1), [0.0, v0], events=leave, rtol=1e-11, atol=1e-14,
                                    first_step=1e-7)
    expected = -sol.y_events[0][0][1] / v0
    assert 0.5 < expected < 0.95
    assert restitution == pytest.approx(expected, rel=0.01)


def test_sliding_friction_decelerates_at_mu_g():
    mu, g, vx = 0.3, 9.80665, 5.0
    b = ModelBuilder(gravity=(0.0, 0.0, g))
    n = b.add_node([0.0, 0.0, 0.0], mass=100.0)
    b.add_plane_contact(n, 1.0e7, 1.0e6, mu, slip_velocity=1e-3)
    model = b.build()
    st = new_state(model)
    st.u[model.dof[n, 2]] = 100.0 * g / 1.0e7  # resting in static equilibrium on the deck
    st.v[model.dof[n, 0]] = vx
    s = Solver(model, 1e-3)
    s.start(st)
    h, _, _ = s.run(st, 1000, record_dofs=[model.dof[n, 0]])
    t = 1e-3 * np.arange(h.shape[0])
    sliding = t < 1.2  # well before it stops at vx / (mu g) = 1.7 s
    decel = -np.polyfit(t[sliding], h[sliding, 0], 2)[0] * 2.0
    assert decel == pytest.approx(mu * g, rel=0.01)


def test_damped_contacting_cable_energy_balance():
    """A damped cable sags under gravity onto a moving deck with friction: kinetic + stored + dissipated
    energy equals the work of gravity and of the moving deck, within 1 % of the input."""
    g = 9.80665
    b = ModelBuilder(gravity=(0.0, 0.0, g))
    n_el, length = 30, 30.0
    nodes = [b.add_node([length * k / n_el, 0.0, -1.0]) for k in range(n_el + 1)]
    for i, j in zip(nodes[:-1], nodes[1:]):
        b.add_bar(i, j, ea=EA, mass_per_length=MU, damping=2.0e4, tension_only=True,
                  rest_length=1.02 * length / n_el)  # 2 % slack: it sags onto the deck
    b.fix(nodes[0])
    b.fix(nodes[-1])
    for k in nodes[1:-1]:
        b.add_plane_contact(k, 2.0e5, 5.0e4, 0.4, slip_velocity=0.01)
    model = b.build()
    st = new_state(model)
    st.plane[:] = [0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.5, 0.0, 0.0]  # the deck slides at 0.5 m/s along x
    s = Solver(model, 2.5e-4)
    s.start(st)
    _, e, _ = s.run(st, 8000)
    inputs = e[:, E_EXTERNAL]
    balance = e[:, E_KINETIC] + e[:, E_STRAIN] + e[:, E_DISSIPATED] - inputs - (e[0, E_KINETIC] + e[0, E_STRAIN])
    assert np.max(np.abs(inputs)) > 100.0
    assert e[-1, E_DISSIPATED] > 0.2 * inputs[-1]  # damping and friction really work
    assert np.max(np.abs(balance)) < 0.01 * np.max(np.abs(inputs))


def test_large_rotation_pendulum_matches_the_ode():
    """A stiff bar with a mass at its end, pinned at the origin, released horizontally: it swings
    through 180 degrees like a rigid pendulum, theta'' = -(g / L) sin(theta)."""
    g, length, m = 9.80665, 2.0, 5.0
    b = ModelBuilder(gravity=(0.0, 0.0, g))
    pin = b.add_node([0.0, 0.0, 0.0])
    bob = b.add_node([length, 0.0, 0.0], mass=m)
    b.add_bar(pin, bob, ea=1.0e9)
    b.fix(pin)
    b.fix(bob, (1,))
    model = b.build()
    st = new_state(model)
    dt, n = 1e-3, 3000
    s = Solver(model, dt)
    s.start(st)
    h, e, _ = s.run(st, n, record_dofs=[model.dof[bob, 0], model.dof[bob, 2]])
    x, z = length + h[:, 0], h[:, 1]
    theta = np.arctan2(z, x)  # angle below the horizontal (z down)
    t = dt * np.arange(n + 1)
    sol = scipy.integrate.solve_ivp(lambda _, y: [y[1], g / length * math.cos(y[0])], (0, t[-1]), [0.0, 0.0],
                                    t_eval=t, rtol=1e-11, atol=1e-12)
    assert np.max(theta) > 3.0  # swings to the far side: large rotation
    assert np.max(np.abs(np.hypot(x, z) - length)) < 1e-6  # the bar keeps its length
    assert np.max(np.abs(np.unwrap(theta) - sol.y[0])) * length < 0.005 * length
    total = e[:, E_KINETIC] + e[:, E_STRAIN] - e[:, E_EXTERNAL]
    assert np.ptp(total) < 1e-3 * m * g * length


def test_hook_node_catches_a_cable_and_slides_along_it():
    """A 500 kg node hits a pre-tensioned cable off-centre at 20 m/s: the cable stops it without
    letting it through (then throws it back: with fixed ends nothing absorbs the energy), the node
    slides along the cable toward the middle (frictionless throat), and energy balances."""
    span, n_el, radius = 20.0, 20, 0.05
    b = ModelBuilder()
    cable = [b.add_node([span * k / n_el, 0.0, 0.0]) for k in range(n_el + 1)]
    for i, j in zip(cable[:-1], cable[1:]):
        b.add_bar(i, j, ea=EA, mass_per_length=MU, tension_only=True, rest_length=span / n_el / 1.002,
                  damping=1.0e4)
    b.fix(cable[0])
    b.fix(cable[-1])
    for k in cable:
        b.fix(k, (2,))
    hook = b.add_node([5.3, -2 * radius, 0.0], mass=500.0)
    b.fix(hook, (2,))
    b.add_cable_contact(hook, cable, radius=radius, stiffness=5.0e7, damping=1.0e5, onset=1e-3)
    model = b.build()
    st = new_state(model)
    st.v[model.dof[hook, 1]] = 20.0
    dt = 2e-4
    s = Solver(model, dt)
    s.start(st)
    rec = [model.dof[hook, 0], model.dof[hook, 1]] + [model.dof[k, 1] for k in cable]
    h, e, _ = s.run(st, 3000, record_dofs=rec)
    x_hook, y_hook = model.x0[hook, 0] + h[:, 0], model.x0[hook, 1] + h[:, 1]
    vy = np.diff(y_hook) / dt
    stop = int(np.argmax(y_hook))  # deepest point of the catch
    assert y_hook[stop] > 1.0 and abs(vy[stop]) < 0.5  # stopped after pushing the cable over a metre
    # At every step the hook is behind the cable: not further along y than the cable's deepest node.
    assert np.all(y_hook <= h[:, 2:].max(axis=1) + radius)
    # The cable's V pushes the off-centre hook along it, toward the middle.
    assert x_hook[stop] - 5.3 > 0.01 and x_hook[stop + 1] > x_hook[stop]
    balance = e[:, E_KINETIC] + e[:, E_STRAIN] + e[:, E_DISSIPATED] - e[:, E_EXTERNAL] - (e[0, 0] + e[0, 1])
    assert np.max(np.abs(balance)) < 0.01 * e[0, E_KINETIC]


def _ring_pulled_off_centre(friction: float, slide: bool, pull_m: float = 2.0, t_end: float = 4.0):
    """A ring captures a taut 20 m rope (40 bars, EA 1 MN) 5.25 m from one anchor and is pulled
    pull_m sideways over t_end, then held 1 s; slide: the rope's bars given to the contact. Returns
    (model, state, the pull's magnitude [N] and the energies at each step)."""
    span, n_el = 20.0, 40
    b, cable = _line(n_el, span, ea=1.0e6, tension_only=True, rest_length=span / n_el / 1.001, damping=2.0e3)
    b.fix(cable[0])
    b.fix(cable[-1])
    for k in cable:
        b.fix(k, (2,))
    ring = b.add_node([5.25, 0.049, 0.0])  # the rope at the ring's trailing edge: caught, and pulled at once
    b.fix(ring, (0, 2))
    b.prescribe(ring, 1, [0.0, t_end, t_end + 10.0], [0.0, pull_m, pull_m])
    b.add_cable_contact(ring, cable, radius=0.05, stiffness=1.0e7, capture=True,
                        cable_bars=list(range(n_el)) if slide else None, damping=1.0e4, friction=friction,
                        slip_velocity=0.05, onset=1e-3)
    model = b.build()
    st = new_state(model)
    dt = 2e-4
    s = Solver(model, dt)
    s.start(st)
    pulls, energy = [], []
    for _ in range(int((t_end + 1.0) / dt)):
        s.step(st)
        pulls.append(np.linalg.norm(st.segment_force.sum(axis=0)))
        energy.append(st.energy.copy())
    return model, st, np.array(pulls), np.array(energy)


@pytest.mark.parametrize("friction", [0.0, 0.3])
def test_a_captured_rope_slides_through_the_ring_under_the_capstan_law(friction):
    """A ring captures a taut rope 5.25 m from one anchor of 20 m and is pulled 2 m sideways, slowly.
    The rope slides through the ring until its two sides' tensions are equal (frictionless) or
    within the capstan ratio exp(mu theta) of each other, theta the rope's turn at the ring; without
    the slide (the rope passing the ring as nodes) the frictionless ring holds them 11 % apart. Once
    the rope is taut the ring holds it throughout, and energy balances with the friction's work in
    the dissipated energy."""
    model, st, pulls, e = _ring_pulled_off_centre(friction, slide=True)
    assert st.segment_capture_t[0] >= 0.0
    cone = math.exp(friction * (math.atan2(2.0, 5.25) + math.atan2(2.0, 14.75)))
    ratio = st.bar_force[0] / st.bar_force[-1]  # the short side's tension at its anchor over the long one's
    if friction == 0.0:
        assert ratio == pytest.approx(1.0, abs=0.01)
        _, held, _, _ = _ring_pulled_off_centre(friction, slide=False)
        assert abs(held.bar_force[0] / held.bar_force[-1] - 1.0) > 0.05
    else:
        assert 0.98 / cone < ratio < 1.02 * cone
    assert np.any(st.bar_rest != model.bars.rest_length)  # it slid by rest lengths
    assert pulls[int(2.0 / 2e-4):].min() > 0.0  # from 2 s (the rope taut) to the end
    balance = e[:, E_KINETIC] + e[:, E_STRAIN] + e[:, E_DISSIPATED] - e[:, E_EXTERNAL]
    assert np.max(np.abs(balance - balance[0])) < 1e-3 * e[:, E_STRAIN].max()
