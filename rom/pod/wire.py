"""The POD-ECSW ROM of one wire's arresting gear, driven by the hook throat's path (the offline half:
full-order runs, snapshots, basis, weights; rom/pod/reduced.py steps it).

The component is fullorder.arrest.build_wire_model: the pendant, purchase cables, dampers and engine,
and the throat as a massless node whose position is prescribed. Its interface force is the force of
the pendant on the throat (the hook load). Every wire of a carrier has the same gear and the same
pendant mesh (fine everywhere), so one model at wire 1, fed throat positions relative to the wire,
serves them all. Kept whole: the throat's contact with the pendant (where the load enters), the
sheave cables, the dampers and the engine (7 elements); ECSW samples the pendant and purchase-cable
bars and the deck supports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fullorder.arrest import ArrestSetup, WireModel, build_wire_model
from fullorder.integrators.generalized_alpha import newmark
from fullorder.model import new_state
from fullorder.solver import Solver

from .basis import pod_basis
from .ecsw import ecsw_weights, projected_element_forces
from .reduced import ReducedModel, initialize_reduced, new_reduced_state, reduced_model, reduced_run

SAMPLED_SETS = ("bars", "contacts")         # ECSW-sampled; the springs and sheave cables are kept whole
THROAT_START_M = (-8.0, 0.0, -0.6)          # the wire model's throat reference, relative to the wire


class ThroatPath(NamedTuple):
    """The throat's path relative to its wire (x from the wire along the landing axis, y to
    starboard, z down) [m], sampled at t_s [s]."""
    t_s: np.ndarray           # (n,)
    position_m: np.ndarray    # (n, 3)
    velocity_mps: np.ndarray  # (n, 3)


def engaged_throat_path(run: dict, wires_x_m) -> tuple[int, ThroatPath]:
    """The wire a dataset run engaged and the throat's path from the moment that wire entered its
    model (rom.dataset.read_run's dict of a landing or an arresting-gear run)."""
    a, attrs = run["arrays"], run["attrs"]
    wire = attrs["summary"].get("wire")
    if not attrs["summary"].get("engaged") or wire is None:
        raise ValueError(f"run {attrs.get('run_id')} engaged no wire: it has no arresting-gear load to learn")
    segment = next(k for k, s in enumerate(attrs["segments"]) if s["wire"] == wire)
    t, path = a["t_s"], a["interface/arresting_gear/throat"]
    keep = t >= a[f"snapshots/{segment}/t_s"][0] - 1e-9
    rel = path[keep, :3] - np.array([wires_x_m[wire - 1], 0.0, 0.0])
    return wire - 1, ThroatPath(t[keep] - t[keep][0], rel, path[keep, 3:])


def wire_model(setup: ArrestSetup) -> WireModel:
    """The wire component every wire shares: wire 1's gear with the throat at THROAT_START_M from it."""
    start = np.asarray(THROAT_START_M) + np.array([setup.wires_x_m[0], 0.0, 0.0])
    return build_wire_model(setup, 0, 0.0, start)


def throat_targets(wm: WireModel, path: ThroatPath, dt_s: float):
    """The throat dofs' displacements at the start and at each step's end (steps + 1, 3), and their
    velocity at the start (3,), in model.pres_dofs order."""
    n = int(np.floor(path.t_s[-1] / dt_s + 1e-9))
    t = dt_s * np.arange(n + 1)
    pos = np.column_stack([np.interp(t, path.t_s, path.position_m[:, c]) for c in range(3)])
    pos[:, 0] += wm.wire.x_wire_m
    order = [int(np.argwhere(wm.model.dof[wm.throat, :3] == d)[0, 0]) for d in wm.model.pres_dofs]
    return np.ascontiguousarray((pos - wm.throat_start_m)[:, order]), path.velocity_mps[0, order]


@dataclass
class WireRun:
    """A full-order run of the wire component: the interface force at every step and snapshots."""
    t_s: np.ndarray           # (steps,) s, each step's end
    force_N: np.ndarray       # (steps, 3) force of the pendant on the throat, model.pres_dofs order
    u: np.ndarray             # (snapshots, n_dof)
    v: np.ndarray             # (snapshots, n_dof)


def run_wire_fullorder(wm: WireModel, path: ThroatPath, dt_s: float,
                       snapshot_every: int = 0) -> WireRun:
    """The full-order wire component along the throat's path (Newmark, the FOM's tolerances); a
    snapshot of u, v every `snapshot_every` steps (0: none)."""
    m = wm.model
    disp, v0 = throat_targets(wm, path, dt_s)
    targets = disp[1:]
    st = new_state(m)
    solver = Solver(m, dt_s, newmark())
    st.u[m.pres_dofs], st.v[m.pres_dofs] = disp[0], v0
    solver.start(st)
    force = np.zeros_like(targets)
    us, vs = [], []
    for k in range(targets.shape[0]):
        solver.step(st, prescribed=targets[k])
        force[k] = -st.f_int[m.pres_dofs]
        if snapshot_every and k % snapshot_every == 0:
            us.append(st.u.copy())
            vs.append(st.v.copy())
    return WireRun(dt_s * np.arange(1, targets.shape[0] + 1), force, np.array(us).reshape(-1, m.n_dof),
                   np.array(vs).reshape(-1, m.n_dof))


class WireRom(NamedTuple):
    """The trained POD-ECSW wire ROM and what it was built from."""
    reduced: ReducedModel
    modes: int
    captured: float                 # energy fraction of the modes
    sampled: dict                   # set -> (elements, weights)
    ecsw_residual: dict             # set -> relative residual reached


def train_wire_rom(wm: WireModel, runs: list[WireRun], energy_tol: float = 1e-6, ecsw_tol: float | None = 1e-3,
                   max_modes: int | None = None, progress=None) -> WireRom:
    """POD of the runs' snapshots on the free dofs (mass-weighted; u_ref = the model as built), ECSW
    weights per sampled set on the projected element forces, the other sets kept whole (every set,
    with ecsw_tol None: POD without hyper-reduction). progress(text): called as each stage starts."""
    m = wm.model
    u = np.concatenate([r.u for r in runs])
    v = np.concatenate([r.v for r in runs])
    if progress:
        progress(f"POD of {u.shape[0]} snapshots")
    pod = pod_basis(u, m.mass, energy_tol=energy_tol, max_modes=max_modes, dofs=m.free)
    basis = pod.modes
    elements, residual = {}, {}
    for name in SAMPLED_SETS if ecsw_tol is not None else ():
        if progress:
            progress(f"ECSW weights of the {name} on {basis.shape[1]} modes")
        g = projected_element_forces(m, name, basis, u, v)
        w = ecsw_weights(g, tol=ecsw_tol)
        elements[name], residual[name] = (w.elements, w.weights), w.residual
    rm = wire_reduced_model(wm, basis, elements)
    return WireRom(rm, basis.shape[1], pod.captured, {k: elements[k] for k in SAMPLED_SETS}, residual)


def wire_rom_record(rom: WireRom, wm: WireModel) -> dict:
    """A trained wire ROM's sizes: modes, sampled and kept-whole elements, dofs, ECSW residuals."""
    m = wm.model
    return {"modes": rom.modes, "sampled": {k: int(v[0].size) for k, v in rom.sampled.items()},
            "elements": {k: int(getattr(m, k).nodes.shape[0]) for k in rom.sampled},
            "kept_whole": {k: int(getattr(m, k).nodes.shape[0]) for k in ("springs", "sheave_cables")}
            | {"segment_contacts": int(m.segment_contacts.radius.size)},
            "sample_dofs": int(rom.reduced.sample.n_dof), "model_dofs": int(m.n_dof),
            "ecsw_residual": rom.ecsw_residual}


def wire_reduced_model(wm: WireModel, basis: np.ndarray, sampled: dict) -> ReducedModel:
    """The reduced wire on basis (n_dof, r) with the ECSW elements and weights of the SAMPLED_SETS
    in sampled ({set: (elements, weights)}; a set left out is kept whole, as are the springs, the
    sheave cables and the throat-pendant contact)."""
    m = wm.model
    elements = dict(sampled)
    for name in {"springs", "sheave_cables", *SAMPLED_SETS} - set(elements):
        n = getattr(m, name).nodes.shape[0]
        elements[name] = (np.arange(n), np.ones(n))
    return reduced_model(m, basis, elements, segment_contacts=True)


def engaged_paths(data_dir, kinds, wires_x_m) -> list[tuple[str, int, ThroatPath]]:
    """(run id, wire index, throat path) of every engaged run of the given kinds in a dataset."""
    from pathlib import Path

    from rom.dataset import read_run

    out = []
    for f in sorted((Path(data_dir) / "runs").glob("*.h5")):
        if f.stem.split("-")[0] not in kinds:
            continue
        run = read_run(f)
        if run["attrs"]["summary"].get("engaged"):
            out.append((f.stem, *engaged_throat_path(run, wires_x_m)))
    return out


def path_envelope(paths) -> tuple[np.ndarray, np.ndarray]:
    """The range (lo, hi) of the throat's position relative to its wire and velocity over the paths
    (rom.pod.arresting_gear.THROAT_FEATURES)."""
    rows = np.concatenate([np.column_stack([p.position_m, p.velocity_mps]) for p in paths])
    return rows.min(axis=0), rows.max(axis=0)


def run_wire_rom(rom: WireRom, wm: WireModel, path: ThroatPath, dt_s: float,
                 max_iter: int = 25, max_cuts: int = 6) -> WireRun:
    """The ROM along the throat's path: the interface force at every step (no snapshots)."""
    disp, v0 = throat_targets(wm, path, dt_s)
    targets = disp[1:]
    rm = rom.reduced
    rs = new_reduced_state(rm)
    rs.pres_u[:], rs.pres_v[:] = disp[0], v0
    initialize_reduced(rm, rs)
    q = np.zeros((targets.shape[0], rm.basis.shape[1]))
    force = np.zeros_like(targets)
    done = reduced_run(rm, rs, dt_s, 0.25, 0.5, 1e-8, 1e-6, max_iter, max_cuts, targets, q, force)
    if done < targets.shape[0]:
        raise RuntimeError(f"the wire ROM did not converge at step {done + 1} (t = {(done + 1) * dt_s:.4f} s)")
    empty = np.zeros((0, rm.basis.shape[0]))
    return WireRun(dt_s * np.arange(1, targets.shape[0] + 1), force, empty, empty)
