"""Every element's tangent (ck K + cc C) is the derivative of its internal force, checked by finite
differences at random states: the consistent tangent that makes Newton converge quadratically."""

import numpy as np
import pytest

from fullorder.assembly import assemble
from fullorder.linalg import band_to_dense
from fullorder.model import ModelBuilder, new_state


def _model():
    b = ModelBuilder()
    n0 = b.add_node([0.0, 0.0, 0.0], mass=1.0)
    n1 = b.add_node([1.0, 0.2, 0.1], mass=1.0)
    n2 = b.add_node([2.0, -0.1, 0.05], mass=1.0)
    hook = b.add_node([1.5, 0.03, 0.02], mass=1.0)
    b.add_plane_contact(n0, 1e5, 3e3, 0.4, slip_velocity=0.01, onset=1e-3)
    b.add_bar(n0, n1, ea=1e5, damping=50.0, tension_only=True, rest_length=0.9, damping_onset=0.05)
    b.add_bar(n1, n2, ea=2e5, damping=20.0)
    b.add_spring(n2, None, [-1, 0, 1], [-1e4, 0, 2e4], damping=30.0, exponent=2.0, anchor=[3, 0, 0])
    b.add_cable_contact(hook, [n1, n2], radius=0.1, stiffness=1e5, damping=1e3, friction=0.3, onset=1e-3)
    body = b.add_node([0.5, 1.0, 0.0], ndof=6)
    arm = b.add_node([0.8, 1.2, 0.1], ndof=6)
    ball = b.add_node([0.2, 1.1, -0.2])
    b.add_rigid_body(body, 10.0, np.diag([1.0, 2.0, 3.0]))
    b.add_joint(body, ball, stiffness=1e5, damping=1e2)                                  # spherical
    b.add_joint(body, arm, stiffness=2e5, damping=5e1, axis=(0.0, 0.0, 1.0), axis_stiffness=3e4)  # revolute
    return b.build()


def _tangents(model, st):
    out = {}
    for name, (ck, cc) in {"K": (1.0, 0.0), "C": (0.0, 1.0)}.items():
        st.matrix[:] = 0.0
        assemble(model, st, st.u, st.v, np.zeros(model.n_dof), st.matrix, ck, cc)
        full = np.zeros((model.n_dof, model.n_dof))
        full[np.ix_(model.free, model.free)] = band_to_dense(st.matrix, model.band)
        out[name] = full
    return out


@pytest.mark.parametrize("seed", range(4))
def test_tangents_match_finite_differences(seed):
    model = _model()
    st = new_state(model)
    rng = np.random.default_rng(seed)
    st.u[:] = rng.normal(0.0, 0.01, model.n_dof)
    st.u[2] = 0.004                       # node 0 penetrates the deck plane (z down, normal -z)
    st.u[model.dof[3, 1]] = -0.05         # the hook node is inside the cable's contact radius
    st.v[:] = rng.normal(0.0, 0.05, model.n_dof)
    st.plane[6:9] = [0.01, -0.02, 0.0]
    for node in (4, 5):  # rotated bodies: the joints' rotation terms matter
        ang = rng.normal(0.0, 0.3, 3)
        th = np.linalg.norm(ang)
        kx = np.array([[0, -ang[2], ang[1]], [ang[2], 0, -ang[0]], [-ang[1], ang[0], 0]]) / th
        st.rot[node] = np.eye(3) + np.sin(th) * kx + (1 - np.cos(th)) * kx @ kx
    tangents = _tangents(model, st)

    def force(u, v):
        f = np.zeros(model.n_dof)
        assemble(model, st, u, v, f, st.matrix, 0.0, 0.0)
        return f

    assert np.abs(st.segment_force).max() > 0.0 and np.abs(st.contact_force).max() > 0.0  # all active
    h = 1e-7
    eye = np.eye(model.n_dof)
    k_fd = np.column_stack([(force(st.u + h * e, st.v) - force(st.u - h * e, st.v)) / (2 * h) for e in eye])
    c_fd = np.column_stack([(force(st.u, st.v + h * e) - force(st.u, st.v - h * e)) / (2 * h) for e in eye])
    assert np.abs(tangents["K"] - k_fd).max() <= 1e-5 * np.abs(k_fd).max()
    assert np.abs(tangents["C"] - c_fd).max() <= 1e-5 * np.abs(c_fd).max()
