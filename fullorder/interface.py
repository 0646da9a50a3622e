"""Interface wrenches: the force and moment that a subset of a model's elements exerts on one node
(the landing gears' and the hook's loads on the airframe body, split by component).

The subset is the model with only the chosen elements (same nodes and dofs); its internal force at
the node is evaluated with the element kernels on the full model's converged state, so each
component's wrench is exact and the components' wrenches add up to the node's total.
"""

from __future__ import annotations

import numpy as np

from .assembly import assemble
from .model import FEModel, FEState, new_state

ELEMENT_SETS = ("bars", "springs", "contacts", "beams", "joints", "sheave_cables", "struts", "tires",
                "torsion_springs")


def _take(elements, index: np.ndarray):
    return type(elements)(*(np.ascontiguousarray(a[index]) for a in elements))


def subset_model(model: FEModel, **elements) -> FEModel:
    """The model with only the given elements of each set (set name -> indices); sets not named
    are left empty, and so are the node-segment contacts."""
    unknown = set(elements) - set(ELEMENT_SETS)
    if unknown:
        raise ValueError(f"unknown element sets {sorted(unknown)}; allowed: {', '.join(ELEMENT_SETS)}")
    parts = {name: _take(getattr(model, name), np.asarray(elements.get(name, ()), dtype=np.int64))
             for name in ELEMENT_SETS}
    sc = model.segment_contacts
    empty = np.zeros(0, dtype=np.int64)
    segs = type(sc)(*(np.ascontiguousarray(a[empty]) for a in sc[:-2]), np.zeros(1, np.int64),
                    np.zeros(0, dtype=sc.group_capture.dtype))
    return model._replace(segment_contacts=segs, **parts)


class InterfaceProbe:
    """Wrench [N, N m, model frame; moment about the node] that an element subset exerts on `node`
    (a 6-dof node) at a converged state."""

    def __init__(self, model: FEModel, node: int, **elements):
        self.model = subset_model(model, **elements)
        self.dofs = model.dof[node]
        if self.dofs[3] < 0:
            raise ValueError(f"node {node} has no rotational dofs: an interface node must be a 6-dof node")
        self.state = new_state(self.model)
        self.force = np.zeros(model.n_dof)

    def wrench(self, st: FEState, out: np.ndarray) -> None:
        """out (6,) = force then moment on the node, from the elements of the subset."""
        sub = self.state
        sub.rot[:] = st.rot          # rotations after the step: no increment on top of them
        sub.u_n[:] = st.u
        sub.plane[:] = st.plane
        sub.t[0] = st.t[0]
        assemble(self.model, sub, st.u, st.v, self.force, sub.matrix, 0.0, 0.0)
        out[:] = -self.force[self.dofs]
