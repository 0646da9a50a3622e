"""Cable problems built identically in this FEM and in OpenSeesPy, the independent reference solver.

OpenSees' corotTruss measures strain from the initial length L and adds an initial strain eps0; this
code measures it from the rest length L0. With E_os = E L/L0 and eps0 = 1 - L0/L the two axial laws
are the same function of the current length, so the models agree to round-off. openseespy is a test
and benchmark dependency, imported only here.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .integrators.generalized_alpha import newmark
from .model import FEModel, ModelBuilder, new_state
from .solver import Solver


def _opensees_newmark_analysis(tol_u: float) -> None:
    """The analysis both codes share: Newmark average acceleration, full Newton to an increment tolerance."""
    import openseespy.opensees as ops

    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    ops.test("NormDispIncr", tol_u, 20)
    ops.algorithm("Newton")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")


@dataclass(frozen=True)
class Cable:
    """A straight cable along x between two pins, n_el tension-only bars."""

    n_el: int
    span_m: float = 33.0
    ea_N: float = 5.0e7
    mu_kg_m: float = 5.5
    rest_ratio: float = 1.0 / (1.0 + 2.0e-4)  # L0 / L: < 1 pre-tensioned, > 1 slack
    gravity_mps2: float = 0.0                 # weight along +y, as nodal loads ramped on with the load
    load_N: float = 0.0                       # transverse (y) point load at the middle node
    load_ramp_s: float = 0.01                 # loads rise linearly from 0, so a zero start is consistent

    @property
    def mid(self) -> int:
        return self.n_el // 2

    def model(self) -> FEModel:
        b = ModelBuilder()
        h = self.span_m / self.n_el
        nodes = [b.add_node([h * k, 0.0, 0.0]) for k in range(self.n_el + 1)]
        for i, j in zip(nodes[:-1], nodes[1:]):
            b.add_bar(i, j, ea=self.ea_N, mass_per_length=self.mu_kg_m, tension_only=True,
                      rest_length=h * self.rest_ratio)
        b.fix(nodes[0])
        b.fix(nodes[-1])
        ramp = [0.0, self.load_ramp_s]
        for k in nodes[1:-1]:
            load = self.mu_kg_m * h * self.gravity_mps2 + (self.load_N if k == nodes[self.mid] else 0.0)
            if load:
                b.load(k, 1, ramp, [0.0, load])
        return b.build()

    def run(self, dt: float, n_steps: int, tol_u: float = 1e-8):
        """This FEM, Newmark average acceleration, Newton to an increment tolerance (as OpenSees'
        NormDispIncr). Returns (y of every node per step (n+1, nodes), wall s per step, mean iterations)."""
        model = self.model()
        st = new_state(model)
        s = Solver(model, dt, newmark(), tol_u=tol_u, tol_r=np.inf, max_iter=20)
        s.start(st)
        rec = model.dof[:, 1]
        s.run(st, 1, record_dofs=rec)  # compile before timing
        st = new_state(model)
        s.start(st)
        t0 = time.perf_counter()
        hist, _, iters = s.run(st, n_steps, record_dofs=rec)
        wall = (time.perf_counter() - t0) / n_steps
        return hist, wall, float(iters[1:].mean())

    def run_opensees(self, dt: float, n_steps: int, tol_u: float = 1e-8):
        """The same problem in OpenSeesPy, stepped one step at a time to read the nodes. Returns
        (y of every node per step (n+1, nodes), mean Newton iterations)."""
        import openseespy.opensees as ops

        self._opensees_build(tol_u)
        hist = np.zeros((n_steps + 1, self.n_el + 1))
        iters = 0
        for s in range(n_steps):
            if ops.analyze(1, dt) != 0:
                raise RuntimeError(f"OpenSees failed at step {s}")
            iters += ops.testIter()
            for k in range(self.n_el + 1):
                hist[s + 1, k] = ops.nodeDisp(k + 1, 2)
        ops.wipe()
        return hist, iters / n_steps

    def opensees_step_time(self, dt: float, n_steps: int, tol_u: float = 1e-8) -> float:
        """OpenSees' wall seconds per step, timing one analyze(n_steps) call after the build."""
        import openseespy.opensees as ops

        self._opensees_build(tol_u)
        t0 = time.perf_counter()
        if ops.analyze(n_steps, dt) != 0:
            raise RuntimeError("OpenSees failed")
        wall = (time.perf_counter() - t0) / n_steps
        ops.wipe()
        return wall

    def _opensees_build(self, tol_u: float) -> None:
        import openseespy.opensees as ops

        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 3)
        h = self.span_m / self.n_el
        for k in range(self.n_el + 1):
            ops.node(k + 1, h * k, 0.0, 0.0)
        ops.fix(1, 1, 1, 1)
        ops.fix(self.n_el + 1, 1, 1, 1)
        r = 1.0 / self.rest_ratio  # L / L0
        ops.uniaxialMaterial("Elastic", 1, self.ea_N * r, 0.0, 0.0)  # A = 1; Eneg = 0: tension only
        ops.uniaxialMaterial("InitStrainMaterial", 2, 1, 1.0 - 1.0 / r)
        for k in range(self.n_el):
            ops.element("corotTruss", k + 1, k + 1, k + 2, 1.0, 2, "-rho", self.mu_kg_m)
        ops.timeSeries("Path", 1, "-time", 0.0, self.load_ramp_s, 1.0e6, "-values", 0.0, 1.0, 1.0)
        ops.pattern("Plain", 1, 1)
        for k in range(1, self.n_el):
            load = self.mu_kg_m * h * self.gravity_mps2 + (self.load_N if k == self.mid else 0.0)
            if load:
                ops.load(k + 1, 0.0, load, 0.0)
        _opensees_newmark_analysis(tol_u)


@dataclass(frozen=True)
class Cantilever:
    """A steel cantilever of corotational beams along x under a tip load along z, ramped from zero."""

    n_el: int = 10
    length_m: float = 2.0
    width_m: float = 0.05   # along y
    depth_m: float = 0.1    # along z
    youngs_Pa: float = 2.0e11
    shear_Pa: float = 8.0e10
    density_kg_m3: float = 7850.0
    tip_load_N: float = 5.0e4
    ramp_s: float = 0.02

    @property
    def section(self):
        """(area, I about z, I about y, torsion constant) [m^2, m^4]; J of a 2:1 rectangle (Roark)."""
        b, h = self.width_m, self.depth_m
        return b * h, h * b ** 3 / 12, b * h ** 3 / 12, 0.229 * h * b ** 3

    def run(self, dt: float, n_steps: int, tol_u: float = 1e-8):
        """Tip (x, z) displacement per step (n+1, 2) and mean Newton iterations, Newmark average acceleration."""
        area, i_z, i_y, j = self.section
        b = ModelBuilder()
        nodes = [b.add_node([self.length_m * k / self.n_el, 0.0, 0.0], ndof=6) for k in range(self.n_el + 1)]
        for i, k in zip(nodes[:-1], nodes[1:]):
            # local axis 2 along z: i2 about z, i3 about local 3 (= -y)
            b.add_beam(i, k, self.youngs_Pa, self.shear_Pa, area, i_z, i_y, j, self.depth_m / 2, self.width_m / 2,
                       axis2=(0.0, 0.0, 1.0), mass_per_length=self.density_kg_m3 * area)
        b.fix(nodes[0], range(6))
        b.load(nodes[-1], 2, [0.0, self.ramp_s], [0.0, self.tip_load_N])
        model = b.build()
        st = new_state(model)
        s = Solver(model, dt, newmark(), tol_u=tol_u, tol_r=np.inf, max_iter=20)
        s.start(st)
        hist, _, iters = s.run(st, n_steps, record_dofs=[model.dof[nodes[-1], 0], model.dof[nodes[-1], 2]])
        return hist, float(iters[1:].mean())

    def run_opensees(self, dt: float, n_steps: int, tol_u: float = 1e-8):
        """The same in OpenSeesPy: elasticBeamColumn with the Corotational transformation, lumped mass."""
        import openseespy.opensees as ops

        area, i_z, i_y, j = self.section
        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        for k in range(self.n_el + 1):
            ops.node(k + 1, self.length_m * k / self.n_el, 0.0, 0.0)
        ops.fix(1, 1, 1, 1, 1, 1, 1)
        ops.geomTransf("Corotational", 1, 0.0, -1.0, 0.0)  # local y (our axis 2) = global z
        for k in range(self.n_el):
            ops.element("elasticBeamColumn", k + 1, k + 1, k + 2, area, self.youngs_Pa, self.shear_Pa, j, i_z, i_y,
                        1, "-mass", self.density_kg_m3 * area)
        ops.timeSeries("Path", 1, "-time", 0.0, self.ramp_s, 1.0e6, "-values", 0.0, 1.0, 1.0)
        ops.pattern("Plain", 1, 1)
        ops.load(self.n_el + 1, 0.0, 0.0, self.tip_load_N, 0.0, 0.0, 0.0)
        _opensees_newmark_analysis(tol_u)
        hist = np.zeros((n_steps + 1, 2))
        iters = 0
        for s in range(n_steps):
            if ops.analyze(1, dt) != 0:
                raise RuntimeError(f"OpenSees failed at step {s}")
            iters += ops.testIter()
            hist[s + 1] = ops.nodeDisp(self.n_el + 1, 1), ops.nodeDisp(self.n_el + 1, 3)
        ops.wipe()
        return hist, iters / n_steps
