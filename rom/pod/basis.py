"""Mass-weighted proper orthogonal decomposition of displacement snapshots.

With the lumped mass M, the modes are orthonormal in the kinetic-energy inner product, Phi^T M Phi =
I: the SVD of M^(1/2) U, mapped back by M^(-1/2). The number of modes is the smallest r whose modes
capture at least 1 - energy_tol of the snapshots' sum of squared singular values.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

MASS_FLOOR = 1e-9  # of the largest mass: massless dofs are weighted as if this light


class PodBasis(NamedTuple):
    modes: np.ndarray          # (n, r), M-orthonormal
    singular_values: np.ndarray  # (min(n_snapshots, n),) of M^(1/2) U, all of them
    captured: float            # energy fraction of the r modes kept


def pod_basis(snapshots: np.ndarray, mass: np.ndarray, energy_tol: float = 1e-6,
              max_modes: int | None = None, dofs: np.ndarray | None = None) -> PodBasis:
    """Modes of the snapshots (rows: states, columns: dofs, as the datasets store them) in the mass
    inner product. energy_tol in (0, 1); max_modes caps r; dofs: only these are reduced (a model's
    free dofs), the modes are exactly zero on the others."""
    u = np.asarray(snapshots, float)
    m = np.asarray(mass, float)
    if u.ndim != 2 or u.shape[1] != m.size:
        raise ValueError(f"snapshots must be (states, {m.size} dofs), got {u.shape}")
    if dofs is not None:
        sub = pod_basis(u[:, dofs], m[dofs], energy_tol, max_modes)
        modes = np.zeros((m.size, sub.modes.shape[1]))
        modes[dofs] = sub.modes
        return sub._replace(modes=modes)
    if not 0.0 < energy_tol < 1.0:
        raise ValueError(f"energy_tol must be in (0, 1), got {energy_tol}")
    w = np.sqrt(np.maximum(m, MASS_FLOOR * m.max()))
    _, s, vt = np.linalg.svd(u * w, full_matrices=False)
    energy = s ** 2
    total = energy.sum()
    if total == 0.0:
        raise ValueError("the snapshots are all zero: nothing to reduce")
    cum = np.cumsum(energy) / total
    r = int(np.searchsorted(cum, 1.0 - energy_tol) + 1)
    r = min(r, s.size, max_modes or s.size)
    return PodBasis(np.ascontiguousarray(vt[:r].T / w[:, None]), s, float(cum[r - 1]))
