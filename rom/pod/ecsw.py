"""Energy-conserving sampling and weighting (Farhat et al.): a sparse set of elements with weights
xi >= 0 whose weighted sum of projected element forces matches the full sum over training snapshots,
sum_e xi_e V_e^T f_e(u_k) ~ sum_e V_e^T f_e(u_k) for every snapshot k, to a relative tolerance.

The weights solve min ||xi||_0 subject to ||G xi - b|| <= tol ||b||, xi >= 0, by the greedy
non-negative least squares of Chapman, Avery, Collins and Farhat (2017): add the element whose column
correlates most with the residual, re-solve the NNLS on the chosen set, drop the elements whose
weight vanished, until the tolerance is met. G holds one column per element (its projected force at
every snapshot, stacked), b = G 1.

Element columns come from the full-order element kernels: each element alone in a subset of the model
(fullorder.interface.subset_model), assembled at each snapshot's state and projected on the basis.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.optimize import nnls
from scipy.spatial.transform import Rotation

from fullorder.assembly import assemble
from fullorder.interface import subset_model
from fullorder.model import FEModel, new_state


class EcswWeights(NamedTuple):
    elements: np.ndarray       # (k,) int: indices (into the columns of G) of the sampled elements
    weights: np.ndarray        # (k,) > 0
    residual: float            # ||G xi - b|| / ||b|| reached


def ecsw_weights(g: np.ndarray, b: np.ndarray | None = None, tol: float = 1e-3,
                 max_elements: int | None = None) -> EcswWeights:
    """Sparse non-negative weights for the columns of g (rows: snapshot force components); b
    defaults to the unweighted sum g 1."""
    g = np.asarray(g, float)
    b = g.sum(axis=1) if b is None else np.asarray(b, float)
    norm_b = np.linalg.norm(b)
    if norm_b == 0.0:
        raise ValueError("the projected forces are all zero: nothing to fit")
    n = g.shape[1]
    limit = min(n, max_elements or n)
    chosen: list[int] = []
    xi = np.zeros(0)
    r = b.copy()
    while np.linalg.norm(r) > tol * norm_b and len(chosen) < limit:
        corr = g.T @ r
        corr[chosen] = -np.inf
        e = int(np.argmax(corr))
        if corr[e] <= 0.0:
            break  # no element can lower the residual further
        chosen.append(e)
        xi, _ = nnls(g[:, chosen], b, maxiter=50 * len(chosen))
        keep = xi > 0.0
        chosen = [c for c, k in zip(chosen, keep) if k]
        xi = xi[keep]
        r = b - g[:, chosen] @ xi
    order = np.argsort(chosen)
    return EcswWeights(np.asarray(chosen, dtype=np.int64)[order], xi[order], float(np.linalg.norm(r) / norm_b))


def projected_element_forces(model: FEModel, element_set: str, basis: np.ndarray, u: np.ndarray, v: np.ndarray,
                             rotvec: np.ndarray | None = None) -> np.ndarray:
    """G for the elements of one set: column e stacks basis^T f_e(u_k, v_k) over the snapshots k
    (u, v: (snapshots, n_dof); basis: (n_dof, r); rotvec: (snapshots, nodes, 3), for 6-dof nodes)."""
    n_el = getattr(model, element_set)[0].shape[0]
    n_s, r = u.shape[0], basis.shape[1]
    rot = (np.tile(np.eye(3), (n_s, model.x0.shape[0], 1, 1)) if rotvec is None else
           Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_matrix().reshape(n_s, -1, 3, 3))
    g = np.zeros((n_s * r, n_el))
    f = np.zeros(model.n_dof)
    for e in range(n_el):
        sub = subset_model(model, **{element_set: [e]})
        st = new_state(sub)
        for k in range(n_s):
            st.rot[:] = rot[k]
            st.u_n[:] = u[k]
            assemble(sub, st, u[k], v[k], f, st.matrix, 0.0, 0.0)
            g[k * r:(k + 1) * r, e] = basis.T @ f
    return g
