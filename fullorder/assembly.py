"""Assembly of the internal force vector and the effective tangent over every element set (compiled)."""

from numba import njit

from .elements.bar import bars_assemble
from .elements.beam import beams_assemble
from .elements.contact import contacts_assemble
from .elements.rigid_body import joints_assemble
from .elements.segment_contact import segment_contacts_assemble
from .elements.sheave_cable import sheave_cables_assemble
from .elements.spring import springs_assemble
from .elements.strut import struts_assemble
from .elements.tire import tires_assemble
from .elements.torsion_spring import torsion_springs_assemble


@njit(cache=True)
def assemble(model, st, u, v, f, matrix, ck, cc):
    """f = internal force at (u, v); matrix += ck K + cc C (skipped when both are zero).

    Element forces land in st.bar_force, st.spring_force, st.contact_force, st.segment_force, and the
    diagnostics in st.strut_out, st.tire_out, st.torsion_out. Returns (strain energy, dissipated
    power, power of the moving plane)."""
    f[:] = 0.0
    scratch, blk = st.scratch, st.blk
    # Each set is called only if it has elements: a call hands over the model and the state, whose
    # every array numba increfs and decrefs (about 2 us a call).
    e1 = e2 = e3 = e4 = e5 = e6 = e7 = e8 = e9 = e10 = 0.0
    p1 = p2 = p3 = p4 = p6 = p7 = p8 = p9 = p10 = pp = pp8 = 0.0
    if model.bars.ea.shape[0] > 0:
        e1, p1 = bars_assemble(model, u, v, st.bar_rest, f, matrix, ck, cc, st.bar_force, scratch, blk)
    if model.springs.damping.shape[0] > 0:
        e2, p2 = springs_assemble(model, u, v, f, matrix, ck, cc, st.spring_force, scratch, blk)
    if model.contacts.nodes.shape[0] > 0:
        e3, p3, pp = contacts_assemble(model, u, v, st.plane, f, matrix, ck, cc, st.contact_force, scratch, blk)
    if model.segment_contacts.radius.shape[0] > 0:
        e4, p4 = segment_contacts_assemble(model, st, u, v, f, matrix, ck, cc)
    if model.beams.length.shape[0] > 0:
        e5 = beams_assemble(model, u, st.u_n, st.rot, f, matrix, ck, st.beam_force, st.beam_stress, st.beam_work,
                            st.beam_vec, st.beam_q, st.beam_fa, st.beam_fb, st.beam_jac)
    if model.joints.stiffness.shape[0] > 0:
        e6, p6 = joints_assemble(model, st, u, v, f, matrix, ck, cc)
    if model.struts.nodes.shape[0] > 0:
        e7, p7 = struts_assemble(model, st, u, v, f, matrix, ck, cc)
    if model.tires.nodes.shape[0] > 0:
        e8, p8, pp8 = tires_assemble(model, st, u, v, f, matrix, ck, cc)
    if model.torsion_springs.damping.shape[0] > 0:
        e9, p9 = torsion_springs_assemble(model, st, u, v, f, matrix, ck, cc)
    if model.sheave_cables.ea.shape[0] > 0:
        e10, p10 = sheave_cables_assemble(model, st, u, v, f, matrix, ck, cc)
    return (e1 + e2 + e3 + e4 + e5 + e6 + e7 + e8 + e9 + e10, p1 + p2 + p3 + p4 + p6 + p7 + p8 + p9 + p10,
            pp + pp8)


@njit(cache=True, inline="always")
def table_at(times, values, t, out):
    """out[:] = row of a piecewise-linear table at time t (held beyond its ends)."""
    n = times.shape[0]
    if t <= times[0]:
        out[:] = values[0]
        return
    if t >= times[n - 1]:
        out[:] = values[n - 1]
        return
    i = 0
    while times[i + 1] < t:
        i += 1
    w = (t - times[i]) / (times[i + 1] - times[i])
    for c in range(values.shape[1]):
        out[c] = (1.0 - w) * values[i, c] + w * values[i + 1, c]


@njit(cache=True, inline="always")
def external_force(model, st, t, out):
    """out = tabulated loads at t + gravity on the lumped masses + the user load st.f_user."""
    for d in range(model.n_dof):
        out[d] = st.f_user[d]
    for node in range(model.x0.shape[0]):
        for c in range(3):
            d = model.dof[node, c]
            out[d] += model.mass[d] * model.gravity[c]
    nl = model.load_dofs.shape[0]
    if nl > 0:
        table_at(model.load_times, model.load_values, t, st.load_row)
        for m in range(nl):
            out[model.load_dofs[m]] += st.load_row[m]
