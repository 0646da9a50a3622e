"""Tire on the moving deck plane: nonlinear radial spring with damping, and friction on the slip of
the contact patch, with the wheel's spin as a degree of freedom (spin-up at touchdown).

The axle node W is at height h above the plane (state.plane: point, unit normal n to the free side,
velocity); the tire of radius R is deflected by delta = R - h. The normal force is
F_n = F_r(delta) + c min(1, delta/delta_0) d(delta)/dt, clipped at zero (F_r a piecewise-linear table,
the damping phased in over delta_0 so the force is continuous at touch). The wheel's spin is a
second node's first component: the tread's arc length s (so its velocity is omega R and its mass
I_wheel / R^2). The patch slips at w = v_t - (ds/dt) t, with v_t the axle's velocity over the deck
in the plane and t the rolling direction (a fixed direction projected on the plane); friction is
F_t = -mu F_n w / sqrt(|w|^2 + v_s^2), Coulomb smoothed over v_s. The axle gets F_n n + F_t, the spin
coordinate -F_t . t (the moment of the patch force about the axle, over R). The 7 x 7 tangent (axle
position, axle velocity, spin rate) is a central difference. Diagnostics: normal force, longitudinal
and lateral force, deflection, slip speed.
"""

import math

from numba import njit

from .spring import table_value

N_TIRE_OUT = 5
_FD_STEP = 1e-7
# The columns of TireSet.par (fullorder/model.py), per tire: unloaded radius [m], damping [N s/m],
# deflection over which the damping is phased in [m], Coulomb coefficient, slip velocity [m/s], the
# rolling direction (projected on the plane). One array, as for the struts (elements/strut.py).
TIRE_PARAMETERS = ("radius_m", "damping_N_s_per_m", "damping_onset_m", "friction", "slip_velocity_mps", "roll_x",
                   "roll_y", "roll_z")
_RADIUS, _DAMPING, _ONSET, _FRICTION, _SLIP_V, _ROLL = range(6)


@njit(cache=True, inline="always")
def rolling_direction(par, nx, ny, nz):
    """The rolling direction t of a tire of parameters par (TIRE_PARAMETERS): its roll axis
    projected on the plane of unit normal n, unit."""
    a0, a1, a2 = par[_ROLL], par[_ROLL + 1], par[_ROLL + 2]
    an = a0 * nx + a1 * ny + a2 * nz
    t0, t1, t2 = a0 - an * nx, a1 - an * ny, a2 - an * nz
    tl = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    return t0 / tl, t1 / tl, t2 / tl


@njit(cache=True, inline="always")
def friction_slope(tr, k, plane, out, diag):
    """Tire k's slip friction at its last tire_force (out, diag: what it wrote) linearised in the
    slip: F_t(w + dw) = F_t(w) - a (P - u u^T) dw, P the plane's projector. Returns (a [N s/m],
    u = w / sqrt(|w|^2 + v_s^2) (3), the rolling direction t (3)); a = 0 with no normal force."""
    par = tr.par[k]
    nx, ny, nz = plane[3], plane[4], plane[5]
    t0, t1, t2 = rolling_direction(par, nx, ny, nz)
    fn = diag[0]
    if fn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, t0, t1, t2
    mu_fn = par[_FRICTION] * fn
    sl = math.sqrt(diag[4] * diag[4] + par[_SLIP_V] ** 2)
    # F_t = -mu F_n w / sl = out[0:3] - F_n n, so u = w / sl = -F_t / (mu F_n).
    u0, u1, u2 = -(out[0] - fn * nx) / mu_fn, -(out[1] - fn * ny) / mu_fn, -(out[2] - fn * nz) / mu_fn
    return mu_fn / sl, u0, u1, u2, t0, t1, t2


@njit(cache=True, inline="always")
def tire_force(tr, k, plane, pos, vel, out, diag):
    """Tire k of the group tr (model.tires): force on the axle out[0:3] and generalized force on the
    spin coordinate out[3]. Returns (stored energy, dissipated power, power delivered by the plane)."""
    par = tr.par[k]
    nx, ny, nz = plane[3], plane[4], plane[5]
    h = (pos[0] - plane[0]) * nx + (pos[1] - plane[1]) * ny + (pos[2] - plane[2]) * nz
    delta = par[_RADIUS] - h
    out[0] = out[1] = out[2] = out[3] = 0.0
    diag[0] = diag[1] = diag[2] = diag[4] = 0.0
    diag[3] = delta
    if delta <= 0.0:
        return 0.0, 0.0, 0.0
    r0, r1, r2 = vel[0] - plane[6], vel[1] - plane[7], vel[2] - plane[8]
    vn = r0 * nx + r1 * ny + r2 * nz
    delta_rate = -vn
    fs, _, es = table_value(tr.table_x[k], tr.table_f[k], tr.table_len[k], delta)
    ramp = min(1.0, delta / par[_ONSET])
    fn = fs + par[_DAMPING] * ramp * delta_rate
    if fn <= 0.0:
        return es, fs * delta_rate, 0.0
    t0, t1, t2 = rolling_direction(par, nx, ny, nz)
    spin = vel[3]
    w0, w1, w2 = r0 - vn * nx - spin * t0, r1 - vn * ny - spin * t1, r2 - vn * nz - spin * t2
    sl = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2 + par[_SLIP_V] ** 2)
    mu = par[_FRICTION]
    ft0, ft1, ft2 = -mu * fn * w0 / sl, -mu * fn * w1 / sl, -mu * fn * w2 / sl
    out[0], out[1], out[2] = fn * nx + ft0, fn * ny + ft1, fn * nz + ft2
    out[3] = -(ft0 * t0 + ft1 * t1 + ft2 * t2)
    longitudinal = ft0 * t0 + ft1 * t1 + ft2 * t2
    lat0, lat1, lat2 = ny * t2 - nz * t1, nz * t0 - nx * t2, nx * t1 - ny * t0  # n x t: to the side
    diag[0], diag[1] = fn, longitudinal
    diag[2] = ft0 * lat0 + ft1 * lat1 + ft2 * lat2
    diag[4] = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    dissipated = (fn - fs) * delta_rate - (ft0 * w0 + ft1 * w1 + ft2 * w2)
    plane_power = out[0] * plane[6] + out[1] * plane[7] + out[2] * plane[8]
    return es, dissipated, plane_power


@njit(cache=True, inline="always")
def _tire_dof(model, k, slot):
    """Global dof of input slot 0..3 (axle x, y, z; spin coordinate)."""
    tr = model.tires
    if slot < 3:
        return model.dof[tr.nodes[k, 0], slot]
    return model.dof[tr.nodes[k, 1], 0]


@njit(cache=True)
def tires_assemble(model, st, u, v, f, matrix, ck, cc):
    """Add the tires' forces to f and ck K + cc C to matrix. Returns (energy, dissipated power,
    plane power)."""
    tr = model.tires
    wk = st.elem_work
    pos, vel, frc, fp, fm, dg = wk[0:3], wk[9:13], wk[18:22], wk[27:31], wk[36:40], wk[45:50]
    energy, power, plane_power = 0.0, 0.0, 0.0
    band = model.band
    for k in range(tr.nodes.shape[0]):
        for m in range(4):
            d = _tire_dof(model, k, m)
            if m < 3:
                pos[m] = model.x0[tr.nodes[k, 0], m] + u[d]
            vel[m] = v[d]
        e, p, pp = tire_force(tr, k, st.plane, pos, vel, frc, st.tire_out[k])
        energy += e
        power += p
        plane_power += pp
        if st.tire_out[k, 0] == 0.0:
            continue
        for m in range(4):
            f[_tire_dof(model, k, m)] -= frc[m]
        if ck == 0.0 and cc == 0.0:
            continue
        for j in range(7):
            kind = 0 if j < 3 else 1
            coef = ck if kind == 0 else cc
            slot = j if j < 3 else j - 3
            pc = model.free_index[_tire_dof(model, k, slot)]
            if coef == 0.0 or pc < 0:
                continue
            arr = pos if kind == 0 else vel
            keep = arr[slot]
            arr[slot] = keep + _FD_STEP
            tire_force(tr, k, st.plane, pos, vel, fp, dg)
            arr[slot] = keep - _FD_STEP
            tire_force(tr, k, st.plane, pos, vel, fm, dg)
            arr[slot] = keep
            for m in range(4):
                pr = model.free_index[_tire_dof(model, k, m)]
                if pr < 0 or abs(pr - pc) > band:
                    continue
                matrix[band + pr - pc, pc] -= coef * (fp[m] - fm[m]) / (2.0 * _FD_STEP)
    return energy, power, plane_power
