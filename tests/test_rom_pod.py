"""POD-ECSW: the mass-weighted basis captures the energy it is asked to and is M-orthonormal; ECSW
weights are non-negative and sparse and reproduce the projected internal force of a cable's training
snapshots to the tolerance asked; the reduced step reproduces its training runs (a cable; the
arresting gear driven by the throat's path), is the full-order step on the full basis, and allocates
nothing."""

import math

import numpy as np
import pytest
from numba import njit
from numba.core.runtime import rtsys

from fullorder.arrest import lowpass
from fullorder.assembly import assemble
from fullorder.integrators.generalized_alpha import newmark
from fullorder.interface import SCALED_PARAMETERS, compact_model, subset_model
from fullorder.model import new_state
from fullorder.reference_cases import Cable
from fullorder.solver import Solver
from hil.config import load_config
from hil.scenario.arrest import arrest_setup
from hil.training import rom_geometry
from rom.pod.arresting_gear import (PodArrestingGear, new_pod_state, pod_arrest_step, pod_arresting_gear_from_arrays,
                                    pod_components, pod_engage)
from rom.pod.basis import pod_basis
from rom.pod.ecsw import ecsw_weights, projected_element_forces
from rom.pod.reduced import (full_displacement, initialize_reduced, new_reduced_state, reduced_model, reduced_run,
                             reduced_step)
from rom.pod.wire import (ThroatPath, WireRom, path_envelope, run_wire_fullorder, run_wire_rom, throat_targets,
                          train_wire_rom, wire_model)


def test_pod_of_a_rank_three_set_is_exact_and_mass_orthonormal():
    rng = np.random.default_rng(0)
    mass = rng.uniform(0.5, 3.0, 40)
    shapes = rng.normal(size=(3, 40))
    u = rng.normal(size=(60, 3)) @ shapes
    pod = pod_basis(u, mass, energy_tol=1e-12)
    assert pod.modes.shape == (40, 3)
    np.testing.assert_allclose(pod.modes.T @ (mass[:, None] * pod.modes), np.eye(3), atol=1e-12)
    q = u @ (mass[:, None] * pod.modes)  # M-orthogonal projection
    np.testing.assert_allclose(q @ pod.modes.T, u, atol=1e-10 * np.abs(u).max())


def test_pod_keeps_the_fewest_modes_that_capture_the_energy_asked():
    rng = np.random.default_rng(1)
    u = rng.normal(size=(80, 30)) * np.geomspace(1.0, 1e-4, 30)
    for tol in (1e-2, 1e-4, 1e-6):
        pod = pod_basis(u, np.ones(30), energy_tol=tol)
        e = pod.singular_values ** 2
        r = pod.modes.shape[1]
        assert e[:r].sum() / e.sum() >= 1.0 - tol > e[:r - 1].sum() / e.sum()


@pytest.fixture(scope="module")
def cable_snapshots():
    """A pre-tensioned 40-bar cable hit by a ramped point load at mid-span: 300 steps of 0.2 ms."""
    case = Cable(n_el=40, load_N=2.0e4, load_ramp_s=0.02)
    model = case.model()
    st = new_state(model)
    solver = Solver(model, 2e-4, newmark())
    solver.start(st)
    u, v = [], []
    for _ in range(300):
        solver.step(st)
        u.append(st.u.copy())
        v.append(st.v.copy())
    return model, np.array(u), np.array(v)


def test_ecsw_weights_are_sparse_non_negative_and_reproduce_the_projected_force(cable_snapshots):
    model, u, v = cable_snapshots
    pod = pod_basis(u[::3], model.mass, energy_tol=1e-8, dofs=model.free)
    g = projected_element_forces(model, "bars", pod.modes, u[::3], v[::3])
    for tol in (1e-2, 1e-3):
        w = ecsw_weights(g, tol=tol)
        assert w.residual <= tol and np.all(w.weights > 0.0)
        assert w.elements.size < model.bars.ea.size
        # The weighted sample against the full projected internal force, assembled over every element.
        f = np.zeros(model.n_dof)
        st = new_state(model)
        worst = 0.0
        for k in range(0, u.shape[0], 3):
            st.u_n[:] = u[k]
            assemble(model, st, u[k], v[k], f, st.matrix, 0.0, 0.0)
            full = pod.modes.T @ f
            sampled = g[(k // 3) * pod.modes.shape[1]:(k // 3 + 1) * pod.modes.shape[1], w.elements] @ w.weights
            worst = max(worst, np.linalg.norm(sampled - full))
        total = np.linalg.norm(g.sum(axis=1))
        assert worst <= tol * total


def test_ecsw_recovers_a_sparse_exact_combination():
    rng = np.random.default_rng(2)
    g = np.abs(rng.normal(size=(200, 50)))
    xi = np.zeros(50)
    xi[[3, 17, 40]] = (2.0, 0.5, 1.5)
    w = ecsw_weights(g, g @ xi, tol=1e-10)
    assert w.residual <= 1e-10
    assert set(w.elements) <= {3, 17, 40}


def _mid_y_fullorder(model, u):
    return u[:, model.dof[20, 1]]


def _reduced_history(model, basis, elements, weights, n_steps):
    rm = reduced_model(model, basis, {"bars": (elements, weights)})
    rs = new_reduced_state(rm)
    initialize_reduced(rm, rs)
    q = np.zeros((n_steps, basis.shape[1]))
    done = reduced_run(rm, rs, 2e-4, 0.25, 0.5, 1e-10, 1e-7, 25, 0, np.zeros((n_steps, 0)), q, np.zeros((n_steps, 0)))
    assert done == n_steps
    return rm, rs, full_displacement(rm, q)


@pytest.mark.slow  # 100-140 s each (the full-basis runs, the POD frame's compile)
def test_galerkin_step_on_the_full_basis_and_every_element_is_the_full_order_step(cable_snapshots):
    """With every free dof as a mode and every element at weight 1, the reduced step is the
    full-order Newmark step: same displacements to the solvers' tolerance."""
    model, u, _ = cable_snapshots
    basis = np.zeros((model.n_dof, model.free.size))
    basis[model.free, np.arange(model.free.size)] = 1.0 / np.sqrt(model.mass[model.free])
    n_bars = model.bars.ea.size
    _, _, u_rom = _reduced_history(model, basis, np.arange(n_bars), np.ones(n_bars), 300)
    np.testing.assert_allclose(u_rom, u, atol=1e-7 * np.abs(u).max())


def test_pod_ecsw_reproduces_the_training_case_it_was_built_from(cable_snapshots):
    model, u, v = cable_snapshots
    pod = pod_basis(u[::3], model.mass, energy_tol=1e-8, dofs=model.free)
    g = projected_element_forces(model, "bars", pod.modes, u[::3], v[::3])
    w = ecsw_weights(g, tol=1e-4)
    assert w.elements.size < model.bars.ea.size
    _, _, u_rom = _reduced_history(model, pod.modes, w.elements, w.weights, 300)
    y, y_rom = _mid_y_fullorder(model, u), _mid_y_fullorder(model, u_rom)
    assert np.max(np.abs(y_rom - y)) <= 2e-3 * np.max(np.abs(y))  # measured 8e-4 (POD truncation)


def test_reduced_stepping_allocates_nothing(cable_snapshots):
    model, u, v = cable_snapshots
    pod = pod_basis(u[::3], model.mass, energy_tol=1e-8, dofs=model.free)
    w = ecsw_weights(projected_element_forces(model, "bars", pod.modes, u[::3], v[::3]), tol=1e-3)
    rm = reduced_model(model, pod.modes, {"bars": (w.elements, w.weights)})

    def allocations(n):
        rs = new_reduced_state(rm)
        initialize_reduced(rm, rs)
        q, none = np.zeros((n, pod.modes.shape[1])), np.zeros((n, 0))
        before = rtsys.get_allocation_stats()
        reduced_run(rm, rs, 2e-4, 0.25, 0.5, 1e-10, 1e-7, 25, 0, none, q, none)
        return rtsys.get_allocation_stats().alloc - before.alloc

    allocations(5)  # compile
    assert allocations(200) == allocations(5)


def test_reduced_model_refuses_what_it_cannot_reduce(cable_snapshots):
    model, u, _ = cable_snapshots
    with pytest.raises(ValueError, match="only bars, springs"):
        reduced_model(model, np.eye(model.n_dof)[:, :3], {"beams": ([0], [1.0])})
    with pytest.raises(ValueError, match="zero on the fixed"):
        reduced_model(model, np.eye(model.n_dof)[:, :3], {"bars": ([0], [1.0])})
    with pytest.raises(ValueError, match="basis must be"):
        reduced_model(model, np.eye(5), {"bars": ([0], [1.0])})
    with pytest.raises(ValueError, match="positive weights"):
        reduced_model(model, np.eye(model.n_dof)[:, model.free[:3]], {"bars": ([0, 1], [1.0, 0.0])})


# The arresting gear as a component (rom/pod/wire.py): the throat's path prescribed, the pendant's
# force on it the interface force.

@pytest.fixture(scope="module")
def wire_case():
    """Wire 1 caught 3 m ahead at 60 m/s, 1.5 m off centre, 0.3 s of run-out, full-order at 0.2 ms."""
    wm = wire_model(arrest_setup(load_config()))
    t = np.linspace(0.0, 0.3, 301)
    path = ThroatPath(t, np.column_stack([-3.0 + 60.0 * t - 40.0 * t ** 2, np.full_like(t, 1.5), -0.06 - 0.5 * t]),
                      np.column_stack([60.0 - 80.0 * t, np.zeros_like(t), np.full_like(t, -0.5)]))
    return wm, path, run_wire_fullorder(wm, path, 2e-4, snapshot_every=10)


def _force_30hz(run):
    return lowpass(np.linalg.norm(run.force_N, axis=1), 2e-4, 30.0)


def test_compact_model_weights_scale_each_elements_force(wire_case):
    """The weighted compact model's internal force is the weighted sum of its elements' forces (each
    assembled alone on the full model), at a deformed, moving state; the segment contacts whole."""
    wm, _, run = wire_case
    m = wm.model
    u, v = run.u[-1], run.v[-1]
    rng = np.random.default_rng(3)
    take = {name: np.sort(rng.choice(getattr(m, name).nodes.shape[0], 2, replace=False)) for name in SCALED_PARAMETERS}
    weights = {name: rng.uniform(0.3, 3.0, 2) for name in SCALED_PARAMETERS}
    sample, nodes = compact_model(m, take, weights, segment_contacts=True)
    rows = np.concatenate([m.dof[n][m.dof[n] >= 0] for n in nodes])
    expected = np.zeros(m.n_dof)
    f = np.zeros(m.n_dof)
    for name in SCALED_PARAMETERS:
        for e, w in zip(take[name], weights[name]):
            sub = subset_model(m, **{name: [e]})
            assemble(sub, new_state(sub), u, v, f, np.zeros((1, 1)), 0.0, 0.0)
            expected += w * f
    whole = m._replace(**{name: getattr(subset_model(m), name) for name in SCALED_PARAMETERS})
    st = new_state(whole)
    st.segment_capture_t[:] = 0.0  # captured: the ring law
    assemble(whole, st, u, v, f, st.matrix, 0.0, 0.0)
    expected += f
    sst = new_state(sample)
    sst.segment_capture_t[:] = 0.0
    got = np.zeros(sample.n_dof)
    assemble(sample, sst, u[rows], v[rows], got, sst.matrix, 0.0, 0.0)
    assert np.abs(expected).max() > 1e3
    np.testing.assert_allclose(got, expected[rows], rtol=1e-12, atol=1e-9 * np.abs(expected).max())
    assert np.all(expected[np.setdiff1d(np.arange(m.n_dof), rows)] == 0.0)
    assert sample.mass.max() == 0.0 and sample.pres_dofs.size == 3  # the throat's, prescribed as in the model


@pytest.mark.slow  # 100-140 s each (the full-basis runs, the POD frame's compile)
def test_wire_rom_on_the_full_basis_is_the_full_order_wire(wire_case):
    """Every free dof a mode, every element at weight 1: the reduced step with the prescribed throat
    is the full-order step, through the capture and the run-out (same interface force)."""
    wm, path, run = wire_case
    m = wm.model
    basis = np.zeros((m.n_dof, m.free.size))
    basis[m.free, np.arange(m.free.size)] = 1.0 / np.sqrt(m.mass[m.free])
    whole = {n: (np.arange(getattr(m, n).nodes.shape[0]), np.ones(getattr(m, n).nodes.shape[0]))
             for n in ("bars", "contacts", "springs", "sheave_cables")}
    rom = WireRom(reduced_model(m, basis, whole, segment_contacts=True), basis.shape[1], 1.0, {}, {})
    got = run_wire_rom(rom, wm, path, 2e-4)
    ref = _force_30hz(run)
    assert np.abs(run.force_N).max() > 1e5  # it did catch the wire
    # The throat strikes the pendant at 60 m/s and then rattles in its ring (a rigid path in a stiff
    # penalty contact): within the solvers' tolerances (1e-8) the bounces move, so the contact must
    # start at the same step and the run-out is compared at 30 Hz (measured 0.7 % of the peak).
    def first_contact(r):
        return int(np.argmax(np.abs(r.force_N).max(axis=1) > 0.0))
    assert first_contact(got) == first_contact(run) > 0
    assert np.abs(_force_30hz(got) - ref).max() <= 0.015 * ref.max()


def test_wire_pod_ecsw_converges_to_the_full_order_wire_with_modes(wire_case):
    """POD-ECSW of the run it was trained on: the 30 Hz hook load's error falls as modes are added
    (measured: 23 modes 36 % peak, 15 % NRMSE; 66 modes 2.2 %, 2.1 %); ECSW samples a part of the
    bars and deck supports with non-negative weights."""
    wm, path, run = wire_case
    ref = _force_30hz(run)
    errors = []
    for energy_tol in (1e-6, 1e-10):
        rom = train_wire_rom(wm, [run], energy_tol=energy_tol, ecsw_tol=1e-3)
        for name, (elements, weights) in rom.sampled.items():
            assert np.all(weights > 0.0) and rom.ecsw_residual[name] <= 1e-3
        got = _force_30hz(run_wire_rom(rom, wm, path, 2e-4))
        errors.append((abs(got.max() / ref.max() - 1.0), np.sqrt(np.mean((got - ref) ** 2)) / ref.max(), rom))
    (peak_few, nrmse_few, _), (peak_many, nrmse_many, rom) = errors
    assert rom.sampled["bars"][0].size < wm.model.bars.nodes.shape[0]
    assert peak_many < peak_few and nrmse_many < nrmse_few
    assert peak_many <= 0.04 and nrmse_many <= 0.04


def test_wire_rom_stepping_allocates_nothing(wire_case):
    """The reduced frames with the prescribed throat, the throat contact and the step cuts: no heap
    allocation once running (NRT counters, 400 frames through the catch against 20)."""
    wm, path, run = wire_case
    rom = train_wire_rom(wm, [run], energy_tol=1e-6, ecsw_tol=1e-2)
    rm = rom.reduced
    disp, v0 = throat_targets(wm, path, 2e-4)
    targets = np.ascontiguousarray(disp[1:401])

    def allocations(n):
        rs = new_reduced_state(rm)
        rs.pres_u[:], rs.pres_v[:] = disp[0], v0
        initialize_reduced(rm, rs)
        q, force = np.zeros((n, rom.modes)), np.zeros((n, 3))
        before = rtsys.get_allocation_stats()
        reduced_run(rm, rs, 2e-4, 0.25, 0.5, 1e-8, 1e-6, 25, 6, targets[:n], q, force)
        return rtsys.get_allocation_stats().alloc - before.alloc

    allocations(5)  # compile
    assert allocations(400) == allocations(20)


# The wire ROM as the ground ROMs' arresting gear (rom/pod/arresting_gear.py): engaged, then a 1 ms
# frame at a time from the throat's position and velocity.

@pytest.fixture(scope="module")
def pod_gear(wire_case):
    wm, path, run = wire_case
    rom = train_wire_rom(wm, [run], energy_tol=1e-6, ecsw_tol=1e-2)
    lo, hi = path_envelope([path])
    arrays = pod_components(rom, lo, hi)
    return rom, arrays, pod_arresting_gear_from_arrays(arrays, arrest_setup(load_config()), 0.05)


def _frames(wm, path, gear, k0, n):
    """The throat's path fed as 1 ms frames from frame k0 (engaged there): the pull's magnitude (n,)."""
    wx = wm.wire.x_wire_m
    tf = 1e-3 * np.arange(k0, k0 + n)
    pos = np.column_stack([np.interp(tf, path.t_s, path.position_m[:, c]) for c in range(3)])
    pos[:, 0] += wx
    vel = np.column_stack([np.interp(tf, path.t_s, path.velocity_mps[:, c]) for c in range(3)])
    st = new_pod_state(gear)
    pod_engage(gear, st, wx, np.concatenate([pos[0], vel[0]]))
    out = np.zeros(n)
    before = rtsys.get_allocation_stats().alloc
    _pod_frames(gear, st, pos, vel, out)
    return out, st, rtsys.get_allocation_stats().alloc - before


@njit(cache=True)
def _pod_frames(gear, st, pos, vel, out):
    """pod_arrest_step over frames in one compiled loop (a call from Python unboxes every array)."""
    f = np.zeros(3)
    for k in range(out.shape[0]):
        pod_arrest_step(gear, st, pos[k], vel[k], 1e-3, f)
        out[k] = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])


@pytest.mark.slow  # 100-140 s each (the full-basis runs, the POD frame's compile)
def test_pod_arresting_gear_frames_follow_the_wire_rom_and_allocate_nothing(wire_case, pod_gear):
    """Engaged ahead of the wire and fed 1 ms frames of the throat's position and velocity (5
    reduced steps each, the throat moved linearly), the 10 Hz pull is the wire ROM's on the path
    itself (measured 0.3 % on this 0.3 s path's peak, 5e-5 on a 0.6 s one); engaged at the crossing (the ground ROMs' catch), the
    pendant starts from rest there (measured 4 % lower). Its frames allocate nothing."""
    wm, path, _ = wire_case
    rom, _, gear = pod_gear
    ref = lowpass(np.linalg.norm(run_wire_rom(rom, wm, path, 2e-4).force_N, axis=1), 2e-4, 10.0)
    ahead, st, _ = _frames(wm, path, gear, 0, 299)
    assert st.failed[0] == 0 and st.outside[0] == 0 and st.reduced.work.segment_capture_t[0] > 0.0
    assert abs(lowpass(ahead, 1e-3, 10.0).max() / ref.max() - 1.0) <= 0.01
    crossing = int(np.argmax(path.position_m[:, 0] > 0.0) * (path.t_s[1] - path.t_s[0]) / 1e-3)
    caught, st, _ = _frames(wm, path, gear, crossing, 299 - crossing)
    assert st.reduced.work.segment_capture_t[0] >= 0.0
    assert abs(lowpass(caught, 1e-3, 10.0).max() / ref.max() - 1.0) <= 0.1
    assert st.crosshead[0] > 1.0 and st.purchase.min() > 0.0  # the engine paid out; both purchase cables pull
    assert _frames(wm, path, gear, 0, 200)[2] == _frames(wm, path, gear, 0, 20)[2]


def test_a_prescribed_throat_moves_at_the_velocity_given_where_newmarks_would_ring(pod_gear):
    """The throat's path turns (its velocity steps from 60 to 50 m/s) short of the pendant. Derived
    from the displacements by Newmark (gamma 1/2, undamped), the throat's velocity then alternates
    about 50 m/s by the step's whole size, step after step, and the contact's damping (1e8 N s/m^2)
    would pull with that ringing; given with the displacements (as the POD-ECSW arresting gear gives
    the hook's throat), it is the path's."""
    gear = pod_gear[2]
    rm, h = gear.reduced, gear.substep_s

    def throat_vx(given):
        rs = new_reduced_state(rm)
        rs.pres_v[:] = 0.0
        rs.pres_v[int(np.argmax(gear.pres_axis == 0))] = 60.0
        initialize_reduced(rm, rs)
        vx, x = [], 0.0
        for k in range(12):
            v = 60.0 if k < 4 else 50.0
            x += v * h
            rs.pres_target[:] = 0.0
            rs.pres_target[int(np.argmax(gear.pres_axis == 0))] = x
            rs.pres_target_v[:] = np.nan
            if given:
                rs.pres_target_v[:] = 0.0
                rs.pres_target_v[int(np.argmax(gear.pres_axis == 0))] = v
            assert reduced_step(rm, rs, h, 0.25, 0.5, 1e-8, 1e-6, 25)
            vx.append(rs.pres_v[int(np.argmax(gear.pres_axis == 0))])
        return np.array(vx)

    derived, given = throat_vx(False), throat_vx(True)
    np.testing.assert_allclose(derived[:4], 60.0, rtol=1e-12)
    np.testing.assert_allclose(np.abs(derived[4:] - 50.0), 10.0, rtol=1e-9)  # 40, 60, 40, ...: never settles
    np.testing.assert_allclose(given, [60.0] * 4 + [50.0] * 8, rtol=1e-12)


def test_a_pod_artifact_that_does_not_fit_the_wire_model_is_refused(pod_gear):
    from rom.artifact import Artifact, ArtifactError
    from rom.runtime import ground_rom_from_pod_artifact

    _, arrays, _ = pod_gear
    setup, meta = arrest_setup(load_config()), {"geometry": rom_geometry(load_config()).to_meta()}
    assert isinstance(ground_rom_from_pod_artifact(Artifact("pod", {"arresting_gear": arrays}, meta, "ok.h5"),
                                                   setup).arresting_gear, PodArrestingGear)
    bad = {"basis": {**arrays, "basis": arrays["basis"][:-3]},
           "bars_elements": {**arrays, "bars_elements": arrays["bars_elements"] + 1000},
           "x_min": {**arrays, "x_min": arrays["x_min"][:2]}}
    for what, comp in bad.items():
        with pytest.raises(ArtifactError, match=what):
            ground_rom_from_pod_artifact(Artifact("pod", {"arresting_gear": comp}, meta, "bad.h5"), setup)
    with pytest.raises(ArtifactError, match="lacks arrays"):
        ground_rom_from_pod_artifact(Artifact("pod", {"arresting_gear": {"basis": arrays["basis"]}}, meta, "b.h5"), setup)


def test_the_shipped_pod_sets_envelope_report_gives_its_throat_on_the_traps_clock_and_its_failed_frames():
    """The reduced wire's clock starts one frame before the catch: its first frame outside the
    training paths is reported on the trap's clock, with the frames whose Newton failed."""
    from hil.roms import load_rom
    from rom.runtime import envelope_report, new_ground_state

    st = new_ground_state(load_rom("hil/config/data/ground_rom_pod.h5", load_config()).model, 0.0, 14000.0)
    assert envelope_report(st, None, 1e-3)["arrest"] == {"frames_outside": 0, "first_t_s": None,
                                                         "first_feature": None, "failed_frames": 0}
    st.gear.outside[0], st.gear.failed[0] = 7, 3
    st.gear.first_outside[:] = 0.5, 2.0
    report = envelope_report(st, 1.0, 1e-3)
    assert report["arrest"] == {"frames_outside": 7, "first_t_s": pytest.approx(1.499), "first_feature": "z_m",
                                "failed_frames": 3}
    assert report["frames_outside_total"] == 7
