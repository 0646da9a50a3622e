"""The time-stepping driver: steps, step cutting on non-convergence, external loads from Python.

External loads enter as a callable `loads(t, state) -> (n_dof,)` evaluated once per step at the
start of the step (explicit in the load, like the paper's co-simulation exchange); without one, the
whole run is compiled.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .integrators.generalized_alpha import STEP_OK, STEP_PIVOT, Scheme, initialize, integrate, newmark, step
from .model import N_ENERGY, FEModel, FEState


class FEMConvergenceError(RuntimeError):
    """A step failed to converge even after the allowed step cuts."""


@dataclass
class Solver:
    model: FEModel
    dt: float
    scheme: Scheme = newmark()
    tol_u: float = 1e-8      # m (2-norm of the Newton increment)
    tol_r: float = 1e-6      # relative to the largest force term
    max_iter: int = 25
    max_cuts: int = 6        # each cut halves the step

    def start(self, st: FEState) -> None:
        """Make the initial accelerations and forces consistent with u, v at st.t."""
        initialize(self.model, st)

    def step(self, st: FEState, user_load: np.ndarray | None = None, prescribed: np.ndarray | None = None) -> None:
        """Advance by dt (cutting the step if needed); user_load: extra external force (n_dof);
        prescribed: the prescribed dofs' displacements at the step's end (in model.pres_dofs order)
        instead of their tables (a cut step interpolates them linearly)."""
        st.f_user[:] = 0.0 if user_load is None else user_load
        if prescribed is None:
            st.pres_from_user[0] = 0
            self._advance(st, self.dt, 0, None, None)
        else:
            st.pres_from_user[0] = 1
            self._advance(st, self.dt, 0, st.u[self.model.pres_dofs].copy(), np.asarray(prescribed, float))

    def _advance(self, st: FEState, dt: float, depth: int, start, end) -> None:
        if end is not None:
            st.pres_user[:] = end
        status = step(self.model, st, self.scheme, dt, self.tol_u, self.tol_r, self.max_iter)
        if status == STEP_OK:
            return
        if depth >= self.max_cuts:
            raise FEMConvergenceError(self._diagnose(st, dt, status))
        mid = None if end is None else 0.5 * (start + end)
        self._advance(st, 0.5 * dt, depth + 1, start, mid)
        self._advance(st, 0.5 * dt, depth + 1, mid, end)

    def _diagnose(self, st: FEState, dt: float, status: int) -> str:
        why = "a pivot collapsed in the banded solve" if status == STEP_PIVOT else (
            f"Newton did not converge in {self.max_iter} iterations")
        m = self.model
        worst = ""
        if m.free.size:
            d = int(m.free[np.argmax(np.abs(st.rhs))])
            node = int(np.argwhere(m.dof == d)[0, 0])
            cands = [(abs(st.bar_force[k]), f"bar {k}") for k in range(m.bars.ea.size) if node in m.bars.nodes[k]]
            cands += [(abs(st.spring_force[k]), f"spring {k}") for k in range(m.springs.damping.size)
                      if node in m.springs.nodes[k]]
            cands += [(float(np.linalg.norm(st.contact_force[k])), f"contact {k}")
                      for k in range(m.contacts.nodes.size) if m.contacts.nodes[k] == node]
            worst = f"; largest residual at node {node}" + (f", worst element {max(cands)[1]}" if cands else "")
        return (f"no convergence at t = {st.t[0]:.6f} s after {self.max_cuts} step cuts (dt down to "
                f"{dt:.3e} s): {why}; residual {st.residual[0]:.3e} N{worst}")

    def run(self, st: FEState, n_steps: int, record_dofs=(), loads: Callable | None = None):
        """n_steps steps; returns (history (n+1, len(record_dofs)), energies (n+1, 4), iterations (n+1,))."""
        rec = np.asarray(record_dofs, dtype=np.int64)
        history = np.zeros((n_steps + 1, rec.size))
        energies = np.zeros((n_steps + 1, N_ENERGY))
        iters = np.zeros(n_steps + 1, dtype=np.int64)
        history[0], energies[0] = st.u[rec], st.energy
        k = 0
        while k < n_steps:
            if loads is None:
                done, status = integrate(self.model, st, self.scheme, self.dt, n_steps - k, self.tol_u, self.tol_r,
                                         self.max_iter, rec, history[k:], energies[k:], iters[k:])
                k += done
                if status == STEP_OK:
                    break
                self.step(st)  # the failed step again, with cuts
            else:
                self.step(st, np.asarray(loads(st.t[0], st), dtype=float))
            k += 1
            history[k], energies[k], iters[k] = st.u[rec], st.energy, st.iterations[0]
        return history, energies, iters
