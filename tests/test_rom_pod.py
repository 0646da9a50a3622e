"""POD and ECSW, the offline half of the POD-ECSW ROM: the mass-weighted basis captures the energy
it is asked to and is M-orthonormal; ECSW weights are non-negative and sparse and reproduce the
projected internal force of a cable's training snapshots to the tolerance asked."""

import numpy as np
import pytest
from numba.core.runtime import rtsys

from fullorder.assembly import assemble
from fullorder.integrators.generalized_alpha import newmark
from fullorder.model import new_state
from fullorder.reference_cases import Cable
from fullorder.solver import Solver
from rom.pod.basis import pod_basis
from rom.pod.ecsw import ecsw_weights, projected_element_forces
from rom.pod.reduced import full_displacement, initialize_reduced, new_reduced_state, reduced_model, reduced_run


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
    pod = pod_basis(u[::3], model.mass, energy_tol=1e-8)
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
    done = reduced_run(rm, rs, 2e-4, 0.25, 0.5, 1e-10, 1e-7, 25, n_steps, q)
    assert done == n_steps
    return rm, rs, full_displacement(rm, q)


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
    pod = pod_basis(u[::3], model.mass, energy_tol=1e-8)
    g = projected_element_forces(model, "bars", pod.modes, u[::3], v[::3])
    w = ecsw_weights(g, tol=1e-4)
    assert w.elements.size < model.bars.ea.size
    _, _, u_rom = _reduced_history(model, pod.modes, w.elements, w.weights, 300)
    y, y_rom = _mid_y_fullorder(model, u), _mid_y_fullorder(model, u_rom)
    assert np.max(np.abs(y_rom - y)) <= 2e-3 * np.max(np.abs(y))  # measured 8e-4 (POD truncation)


def test_reduced_stepping_allocates_nothing(cable_snapshots):
    model, u, v = cable_snapshots
    pod = pod_basis(u[::3], model.mass, energy_tol=1e-8)
    w = ecsw_weights(projected_element_forces(model, "bars", pod.modes, u[::3], v[::3]), tol=1e-3)
    rm = reduced_model(model, pod.modes, {"bars": (w.elements, w.weights)})

    def allocations(n):
        rs = new_reduced_state(rm)
        initialize_reduced(rm, rs)
        q = np.zeros((n, pod.modes.shape[1]))
        before = rtsys.get_allocation_stats()
        reduced_run(rm, rs, 2e-4, 0.25, 0.5, 1e-10, 1e-7, 25, n, q)
        return rtsys.get_allocation_stats().alloc - before.alloc

    allocations(5)  # compile
    assert allocations(200) == allocations(5)


def test_reduced_model_refuses_what_it_cannot_reduce(cable_snapshots):
    model, u, _ = cable_snapshots
    with pytest.raises(ValueError, match="only bars"):
        reduced_model(model, np.eye(model.n_dof)[:, :3], {"springs": ([0], [1.0])})
    with pytest.raises(ValueError, match="basis must be"):
        reduced_model(model, np.eye(5), {"bars": ([0], [1.0])})
    with pytest.raises(ValueError, match="positive weights"):
        reduced_model(model, np.eye(model.n_dof)[:, :3], {"bars": ([0, 1], [1.0, 0.0])})
