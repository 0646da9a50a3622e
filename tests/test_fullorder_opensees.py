"""Cross-check against OpenSeesPy on identical models, same Newmark parameters and step."""

import numpy as np

from fullorder.reference_cases import Cable


def test_tension_only_cable_swinging_under_gravity_matches_opensees():
    """24 corotational tension-only bars, pinned at both ends, unstrained at rest: under its weight
    the cable falls into a sag and swings about it."""
    cable = Cable(n_el=24, span_m=24.0, rest_ratio=1.0, gravity_mps2=9.80665, load_ramp_s=0.05)
    ours, _, _ = cable.run(1e-3, 2000)
    ref, _ = cable.run_opensees(1e-3, 2000)
    assert np.abs(ref).max() > 0.3  # it really moves: 0.44 m of sag and swing
    assert np.abs(ours - ref).max() < 0.005 * cable.span_m


def test_pretensioned_cable_under_a_point_load_matches_opensees():
    """The benchmark's cable (anchors.md): 33 m, 1e4 N pre-tension, 200 N ramped at the middle."""
    cable = Cable(n_el=32, load_N=200.0)
    ours, _, _ = cable.run(1e-4, 2000)
    ref, _ = cable.run_opensees(1e-4, 2000)
    assert np.abs(ref[:, cable.mid]).max() > 0.05
    assert np.abs(ours - ref).max() < 1e-9 * cable.span_m


def test_corotational_beam_cantilever_under_a_dynamic_tip_load_matches_opensees():
    """Ten corotational beams, 50 kN ramped on the tip in 20 ms: the tip swings through 14 % of the
    length (geometrically nonlinear) in both codes alike."""
    from fullorder.reference_cases import Cantilever

    beam = Cantilever()
    ours, _ = beam.run(1e-4, 800)
    ref, _ = beam.run_opensees(1e-4, 800)
    assert np.abs(ref[:, 1]).max() > 0.1 * beam.length_m
    assert np.abs(ours - ref).max() < 0.005 * beam.length_m
