"""Interface wrenches: the force and moment that a subset of a model's elements exerts on one node
(the landing gears' and the hook's loads on the airframe body, split by component); and compact
models, a subset of the elements on just the nodes they touch, with weighted parameters (the sampled
mesh of a hyper-reduced model).

The subset is the model with only the chosen elements (same nodes and dofs); its internal force at
the node is evaluated with the element kernels on the full model's converged state, so each
component's wrench is exact and the components' wrenches add up to the node's total.
"""

from __future__ import annotations

import numpy as np

from .assembly import assemble
from .model import FEModel, FEState, free_ordering, new_state

ELEMENT_SETS = ("bars", "springs", "contacts", "beams", "joints", "sheave_cables", "struts", "tires",
                "torsion_springs")


# The parameters that each element's force is linear in, for the sets compact_model can weight: scaling
# them by w scales the element's force and tangent by w (friction coefficients scale with the normal force).
SCALED_PARAMETERS = {"bars": ("ea", "damping"), "springs": ("table_f", "damping", "friction"),
                     "contacts": ("stiffness", "damping"), "sheave_cables": ("ea", "damping")}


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


def compact_model(model: FEModel, elements: dict, weights: dict | None = None,
                  segment_contacts: bool = False) -> tuple[FEModel, np.ndarray]:
    """The given elements (set name -> indices) on only the nodes they touch, renumbered, massless and
    unloaded; `weights` (set name -> one factor per element) multiplies the SCALED_PARAMETERS, so the
    model's internal force is the weighted sum of the elements' forces. The node-segment contacts are
    kept whole (all groups) if asked, their captured cables without the slide through the ring. The
    nodes' fixed and prescribed dofs stay so (same tables).
    Returns (model, the full model's node for each node)."""
    weights = weights or {}
    unknown = (set(elements) - set(ELEMENT_SETS)) | (set(weights) - set(SCALED_PARAMETERS))
    if unknown:
        raise ValueError(f"element sets {sorted(unknown)} cannot be taken or weighted; allowed: "
                         f"{', '.join(ELEMENT_SETS)}, weighted: {', '.join(SCALED_PARAMETERS)}")
    sub = subset_model(model, **elements)
    if segment_contacts:  # whole, without the slide (its cables' bars are the full model's)
        sc = model.segment_contacts
        sub = sub._replace(segment_contacts=sc._replace(bar=-np.ones_like(sc.bar)))
    parts = {}
    for name, w in weights.items():
        w = np.asarray(w, float)
        part = getattr(sub, name)
        if w.shape != part.nodes.shape[:1] or np.any(w <= 0.0):
            raise ValueError(f"weights for {name}: one positive weight per element taken ({part.nodes.shape[0]})")
        parts[name] = part._replace(**{f: getattr(part, f) * w.reshape((-1,) + (1,) * (getattr(part, f).ndim - 1))
                                       for f in SCALED_PARAMETERS[name]})
    sub = sub._replace(**parts)
    sets = [getattr(sub, name) for name in ELEMENT_SETS] + [sub.segment_contacts]
    used = np.unique(np.concatenate([np.ravel(s.nodes) for s in sets] + [np.zeros(0, np.int64)]))
    nodes = used[used >= 0]
    remap = -np.ones(model.x0.shape[0], dtype=np.int64)
    remap[nodes] = np.arange(nodes.size)
    renumbered = {name: s._replace(nodes=np.where(s.nodes >= 0, remap[np.maximum(s.nodes, 0)], -1))
                  for name, s in zip((*ELEMENT_SETS, "segment_contacts"), sets)}
    old_dof = model.dof[nodes]
    dof = -np.ones_like(old_dof)
    count = np.cumsum((old_dof >= 0).sum(axis=1))
    for k in range(nodes.size):
        nd = int((old_dof[k] >= 0).sum())
        dof[k, :nd] = np.arange(count[k] - nd, count[k])
    new_of = -np.ones(model.n_dof, dtype=np.int64)
    new_of[old_dof[old_dof >= 0]] = dof[dof >= 0]
    pres = new_of[model.pres_dofs]
    keep = pres >= 0
    constrained = {int(d) for d in new_of[(model.free_index < 0) & (new_of >= 0)]}
    free, free_index, band = free_ordering(dof, constrained, [s for s in renumbered.values() if s.nodes.ndim == 2])
    n = int(count[-1]) if nodes.size else 0
    return sub._replace(n_dof=n, x0=model.x0[nodes], dof=dof, mass=np.zeros(n), free=free, free_index=free_index,
                        band=band, rigid=_take(model.rigid, np.zeros(0, np.int64)), load_times=np.zeros(1),
                        load_dofs=np.zeros(0, np.int64), load_values=np.zeros((1, 0)), pres_dofs=pres[keep],
                        pres_values=np.ascontiguousarray(model.pres_values[:, keep]), **renumbered), nodes
