"""The arresting hook (paper 2.2.3, Fig. 4): Y-frame and shank as beams of the Table 4 materials.

Two pivot lugs, each a revolute joint about the airframe's pitch axis with half the hold-down
damper (a torsion spring-damper: preload pushing the hook down onto its deployed stop, stiffness and
metering as it swings up). The Y-frame's legs meet at the yoke, a small rigid body carrying the
lateral hinge (revolute about the axis normal to the hook in its plane of symmetry) with the
liquid-spring centring (torsion spring, stops at +-limit). The shank runs to the throat; the hook
point beyond it touches the deck (penalty contact, Hunt-Crossley damping, friction). The throat
catches a pendant: a capturing cable contact (elements/segment_contact.py), added per wire.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import ModelBuilder


@dataclass(frozen=True)
class HookParts:
    lugs: tuple
    yoke: int
    throat: int
    point: int
    beams: list             # every beam of the hook
    beam_parts: list        # "y_frame", "shank" or "point" for each beam
    hold_down: tuple        # torsion-spring indices
    centring: int
    lug_joints: tuple       # the pivots' joint indices (hook to airframe)


def youngs_modulus(shear_gpa: float, bulk_gpa: float) -> float:
    """E [Pa] of an isotropic material from its shear and bulk moduli, E = 9 K G / (3 K + G)."""
    return 9.0 * bulk_gpa * shear_gpa / (3.0 * bulk_gpa + shear_gpa) * 1e9


def _tube(outer: float, wall: float):
    ri = max(0.0, 0.5 * outer - wall)
    ro = 0.5 * outer
    area = math.pi * (ro ** 2 - ri ** 2)
    i2 = math.pi / 4.0 * (ro ** 4 - ri ** 4)
    return area, i2, 2.0 * i2, ro


def _chain(b: ModelBuilder, a: int, end, n: int, material: tuple, section: tuple, axis2, beams: list,
           end_node: bool = False) -> int:
    """Beams from node a to `end` (a point, or an existing node if end_node) in n elements; returns
    the end node."""
    rho, g, k = material
    e = youngs_modulus(g, k)
    area, i2, j, c = section
    start = b.nodes[a].copy()
    end_xyz = b.nodes[end] if end_node else np.asarray(end, float)
    prev = a
    for m in range(1, n + 1):
        nd = end if (end_node and m == n) else b.add_node(start + (end_xyz - start) * m / n, 6)
        beams.append(b.add_beam(prev, nd, e, g * 1e9, area, i2, i2, j, c, c, axis2=axis2, mass_per_length=rho * area,
                                rotary_per_length=rho * i2, exact_tangent=False))
        prev = nd
    return prev


def add_hook(b: ModelBuilder, body: int, hook: dict, geometry: dict, x_cg, r0) -> HookParts:
    """Add the hook (hook: hook.toml, geometry: aircraft.toml [hook]) to the airframe body at x_cg,
    attitude r0 (body -> model frame)."""
    g, mat, sec, con = hook["geometry"], hook["materials"], hook["sections"], hook["contact"]
    ang = math.radians(geometry["deployed_angle_deg"])
    h_b = np.array([-math.cos(ang), 0.0, math.sin(ang)])       # along the hook, pivot to point
    n_b = np.array([math.sin(ang), 0.0, math.cos(ang)])        # lateral hinge axis
    y_b = np.array([0.0, 1.0, 0.0])
    pivot = np.asarray(geometry["pivot_m"], float)
    length = geometry["length_m"]
    if g["y_frame_length_m"] + g["throat_from_point_m"] >= length:
        raise ValueError("hook: y_frame_length_m + throat_from_point_m must be shorter than aircraft hook.length_m")
    to_frame = lambda p: np.asarray(x_cg) + r0 @ p  # noqa: E731
    h, n, y = r0 @ h_b, r0 @ n_b, r0 @ y_b
    yoke_xyz = to_frame(pivot + g["y_frame_length_m"] * h_b)
    material = {part: (mat[f"{part}_density_kg_m3"], mat[f"{part}_shear_GPa"], mat[f"{part}_bulk_GPa"])
                for part in ("hook", "shank", "y_frame")}
    yf = _tube(sec["y_frame_outer_m"], sec["y_frame_wall_m"])
    beams: list = []
    kj = con["joint_stiffness_N_m"]
    hd = hook["hold_down"]
    th = [-2.0, 0.0, 0.1]
    m_hd = [0.5 * (-hd["preload_N_m"] - 2.0 * hd["stiffness_N_m_rad"]), -0.5 * hd["preload_N_m"],
            0.5 * (-hd["preload_N_m"] + 0.1 * hd["stop_stiffness_N_m_rad"])]
    lugs, holds, parts, joints = [], [], [], []
    yoke = b.add_node(yoke_xyz, 6)
    b.add_rigid_body(yoke, sec["yoke_mass_kg"], np.eye(3) * sec["yoke_mass_kg"] * 0.01)
    for side in (-1.0, 1.0):
        lug = b.add_node(to_frame(pivot + side * g["lug_half_width_m"] * y_b), 6)
        _chain(b, lug, yoke, g["y_frame_elements"], material["y_frame"], yf, n, beams, end_node=True)
        parts += ["y_frame"] * g["y_frame_elements"]
        joints.append(b.add_joint(body, lug, kj, axis=y, axis_stiffness=kj))
        holds.append(b.add_torsion_spring(body, lug, y, h, th, m_hd, damping=0.5 * hd["damping_N_m_s"]))
        lugs.append(lug)
    root = b.add_node(yoke_xyz, 6)
    b.add_joint(yoke, root, kj, axis=n, axis_stiffness=kj)
    ce = hook["centring"]
    lim = math.radians(ce["limit_deg"])
    phi = [-lim - 0.1, -lim, lim, lim + 0.1]
    m_c = [-ce["stiffness_N_m_rad"] * lim - 0.1 * ce["stop_stiffness_N_m_rad"], -ce["stiffness_N_m_rad"] * lim,
           ce["stiffness_N_m_rad"] * lim, ce["stiffness_N_m_rad"] * lim + 0.1 * ce["stop_stiffness_N_m_rad"]]
    centring = b.add_torsion_spring(yoke, root, n, h, phi, m_c, damping=ce["damping_N_m_s"])
    throat_xyz = to_frame(pivot + (length - g["throat_from_point_m"]) * h_b)
    throat = _chain(b, root, throat_xyz, g["shank_elements"], material["shank"],
                    _tube(sec["shank_outer_m"], sec["shank_wall_m"]), n, beams)
    point = _chain(b, throat, to_frame(pivot + length * h_b), 1, material["hook"],
                   _tube(sec["hook_outer_m"], sec["hook_outer_m"]), n, beams)
    parts += ["shank"] * g["shank_elements"] + ["point"]
    b.add_plane_contact(point, con["deck_stiffness_N_m"], damping=con["deck_damping_N_s_m2"], friction=con["deck_friction"], slip_velocity=0.05, onset=1e-3)
    return HookParts(tuple(lugs), yoke, throat, point, beams, parts, tuple(holds), centring, tuple(joints))


def add_throat_contact(b: ModelBuilder, hook: dict, gear: dict, throat: int, wire, slide: bool = True) -> int:
    """The throat's capturing contact with a wire's pendant (wire: ArrestingGearParts; its fine
    zone's nodes, and with slide their bars: the pendant slides through the throat), hook.toml
    [contact], the pendant's diameter from arresting_gear.toml. Returns the contact group."""
    con = hook["contact"]
    radius = con["throat_radius_m"] + 0.5 * gear["pendant"]["diameter_m"]
    return b.add_cable_contact(throat, wire.fine, radius, con["cable_stiffness_N_m"], capture=True,
                               cable_bars=wire.fine_bars if slide else None,
                               damping=con["cable_damping_N_s_m2"], friction=con["cable_friction"],
                               slip_velocity=con["cable_slip_velocity_mps"], onset=2e-3)
