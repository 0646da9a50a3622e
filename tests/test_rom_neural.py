"""The neural ROM and the ground frame: torch and the numba runtime agree, training learns a known
dynamical system, the ground frame allocates nothing, mirrors the main gears, catches a wire only
where the throat crosses it on the deck and passes the cables' pull through the hook pivot,
monitors its envelope, and refuses a malformed artifact."""

import numpy as np
import pytest
from numba.core.runtime import rtsys

from rom.artifact import Artifact, ArtifactError
from rom.features import GEAR_DIAGNOSTICS, GEARS, INPUTS, OUTPUTS, ROMS, _point
from rom.neural.runtime import net_from_arrays, net_rollout, new_scratch, tanh_arith
from hil.config import load_config
from hil.scenario.arrest import arrest_setup
from rom.runtime import DIAG, ground_frame, ground_frames, ground_rom_from_artifact, new_ground_state
from rom.sequences import Geometry, Sequence

torch = pytest.importorskip("torch")

from rom.neural.network import LatentGRU  # noqa: E402
from rom.neural.train import train_rom  # noqa: E402

GEOMETRY = Geometry({"nose": (5.0, 0.0, 2.0), "main_left": (-0.6, -1.75, 2.0), "main_right": (-0.6, 1.75, 2.0)},
                    (-3.5, 0.0, 0.9), (-5.3, 0.0, 2.2), (10.0, 22.0, 34.0, 46.0), 16.5, 14000.0)
SETUP = arrest_setup(load_config())


def _random_arrays(rom: str, seed: int, hidden: int = 8, width: int = 12) -> dict:
    torch.manual_seed(seed)
    net = LatentGRU(len(INPUTS[rom]), len(OUTPUTS[rom]), hidden, width)
    arrays = net.export()
    rng = np.random.default_rng(seed)
    n_in, n_out = len(INPUTS[rom]), len(OUTPUTS[rom])
    arrays.update(x_mean=rng.normal(size=n_in), x_std=rng.uniform(0.5, 2.0, n_in), y_mean=rng.normal(size=n_out),
                  y_std=rng.uniform(0.5, 2.0, n_out), x_min=np.full(n_in, -1e3), x_max=np.full(n_in, 1e3))
    return arrays


def _artifact(components=None, meta=None) -> Artifact:
    comps = components or {rom: _random_arrays(rom, k) for k, rom in enumerate(ROMS)}
    return Artifact("neural", comps, meta or {"geometry": GEOMETRY.to_meta()}, "test.h5")


def test_numba_forward_pass_matches_torch():
    arrays = _random_arrays("arrest", 3, hidden=16, width=24)
    rng = np.random.default_rng(0)
    x = rng.normal(size=(400, len(INPUTS["arrest"]))) * 3.0
    net = net_from_arrays(arrays)
    y = np.zeros((400, len(OUTPUTS["arrest"])))
    net_rollout(net, new_scratch(net), x, y)
    ref = LatentGRU.from_arrays(arrays)
    with torch.no_grad():
        xn = torch.from_numpy((x - arrays["x_mean"]) / arrays["x_std"])[None]
        yn, _ = ref(xn)
    y_torch = arrays["y_mean"] + arrays["y_std"] * yn[0].numpy()
    np.testing.assert_allclose(y, y_torch, rtol=0.0, atol=1e-5 * np.abs(y_torch).max())


def test_arithmetic_tanh_is_the_librarys_to_round_off():
    v = np.concatenate([np.linspace(-30.0, 30.0, 200001), np.geomspace(1e-300, 1.0, 600), -np.geomspace(1e-300, 1.0, 600),
                        [0.0, np.inf, -np.inf]])
    got = np.array([tanh_arith(a) for a in v])
    ref = np.tanh(v)
    assert np.all(np.abs(got - ref) <= 2e-15 * np.maximum(np.abs(ref), 1e-300)), np.max(np.abs(got - ref))


def test_training_learns_a_first_order_lag_in_closed_rollout():
    """y = a first-order lag of a random input (tau = 20 frames): the latent state must carry it; the
    rollout from rest (the state never sees y) ends well under the output's spread."""
    rng = np.random.default_rng(1)
    seqs = []
    for k in range(6):
        u = np.cumsum(rng.normal(size=300)) * 0.1
        y = np.zeros(300)
        for i in range(1, 300):
            y[i] = y[i - 1] + (u[i] - y[i - 1]) / 20.0
        x = np.zeros((300, len(INPUTS["nose"])))
        x[:, 0] = u
        out = np.zeros((300, len(OUTPUTS["nose"])))
        out[:, 6] = y  # tire_N
        seqs.append(Sequence("nose", f"s{k}", np.arange(300) * 1e-3, x, out))
    arrays, record = train_rom("nose", seqs, epochs=60, seed=0)
    net = net_from_arrays(arrays)
    y_hat = np.zeros_like(seqs[0].outputs)
    net_rollout(net, new_scratch(net), seqs[0].inputs, y_hat)
    err = np.sqrt(np.mean((y_hat[:, 6] - seqs[0].outputs[:, 6]) ** 2)) / seqs[0].outputs[:, 6].std()
    assert err < 0.3, err
    assert record["final_loss"] < 0.2


def _airframe(y=0.0, roll=0.0, depth=-2.2, vx=60.0):
    x = np.zeros(13)
    x[0], x[1], x[2], x[3], x[5] = 30.0, y, depth, vx, 3.0
    c, s = np.cos(roll / 2), np.sin(roll / 2)
    x[6], x[7] = c, s
    r = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(roll), -np.sin(roll)], [0.0, np.sin(roll), np.cos(roll)]])
    return x, r


def _allocations(rom, n: int) -> int:
    """NRT allocations of one compiled call stepping n frames (the call's own argument handling
    included, the same for every n)."""
    st = new_ground_state(rom, 0.0, 14000.0)
    x, r = _airframe()
    xs = np.tile(x, (n, 1))
    xs[:, 0] += np.arange(n) * 0.06
    rs, ts, out = np.tile(r, (n, 1, 1)), np.arange(n) * 1e-3, np.zeros((n, 6))
    before = rtsys.get_allocation_stats()
    ground_frames(rom, st, ts, xs, rs, out)
    after = rtsys.get_allocation_stats()
    return after.alloc - before.alloc


@pytest.mark.parametrize("neural_gears", [False, True])
def test_ground_frames_allocate_nothing_in_steady_state(neural_gears):
    rom = ground_rom_from_artifact(_artifact(), SETUP, neural_gears)
    _allocations(rom, 10)  # compile
    assert _allocations(rom, 10000) == _allocations(rom, 10)


@pytest.mark.parametrize("neural_gears", [False, True])
def test_main_gears_mirror_each_other_in_a_symmetric_state(neural_gears):
    rom = ground_rom_from_artifact(_artifact(), SETUP, neural_gears)
    st = new_ground_state(rom, 0.0, 14000.0)
    x, r = _airframe()
    for k in range(50):
        ground_frame(rom, st, k * 1e-3, x, r)
    left, right = st.component_wrench[1], st.component_wrench[2]
    np.testing.assert_allclose(right, left * np.array([1, -1, 1, -1, 1, -1]), rtol=1e-12, atol=1e-9)
    assert st.diag[DIAG["main_left_tire_lat_N"]] == pytest.approx(-st.diag[DIAG["main_right_tire_lat_N"]])


def test_the_frame_passes_the_lumped_gears_loads_through_unchanged():
    """The ground frame's gears are the lumped gears stepped on their own (the landing-gears seam,
    inlined into the frame: numba has computed wrong loads when inlining such a seam)."""
    from rom.lumped.landing_gear import LOADS, lumped_gears_run, new_gear_state
    rom = ground_rom_from_artifact(_artifact(), SETUP)
    st = new_ground_state(rom, 0.0, 14000.0)
    n = 300
    x, r = _airframe(roll=0.03, depth=-2.6, vx=55.0)
    xs = np.tile(x, (n, 1))
    xs[:, 0] += np.arange(n) * 0.055
    xs[:, 2] += np.arange(n) * 3e-3  # sinking onto the deck
    rs, ts, out = np.tile(r, (n, 1, 1)), np.arange(n) * 1e-3, np.zeros((n, 6))
    diag = np.zeros((n, len(DIAG)))
    for k in range(n):
        ground_frame(rom, st, ts[k], xs[k], rs[k])
        diag[k] = st.diag
    wrenches, loads = np.zeros((n, 3, 6)), np.zeros((n, 3, len(LOADS)))
    lumped_gears_run(rom.landing_gears, new_gear_state(), xs, rs, 1e-3, wrenches, loads)
    assert loads[:, :, 0].max() > 1e4  # the tires are loaded
    n_diag = len(GEAR_DIAGNOSTICS)
    for g, gear in enumerate(GEARS):
        np.testing.assert_array_equal(diag[:, g * n_diag:(g + 1) * n_diag], loads[:, g, :n_diag], err_msg=gear)
    np.testing.assert_array_equal(st.component_wrench[:3], wrenches[-1])


def test_rigid_point_velocity_is_the_derivative_of_its_position():
    rng = np.random.default_rng(4)
    w, v, p_b = rng.normal(size=3), rng.normal(size=3), np.array([-3.5, 0.2, 0.9])
    from scipy.spatial.transform import Rotation

    def state(t):
        r = Rotation.from_rotvec(w * t).as_matrix()
        x = np.zeros(13)
        x[:3], x[3:6], x[10:13] = v * t, v, r.T @ w  # body rates: R^T omega
        return x, r

    x, r = state(0.3)
    h = 1e-6
    pa, pb = np.array(_point(*state(0.3 + h), p_b)[:3]), np.array(_point(*state(0.3 - h), p_b)[:3])
    np.testing.assert_allclose(np.array(_point(x, r, p_b)[3:]), (pa - pb) / (2 * h), atol=1e-6)


def test_the_envelope_monitor_counts_frames_outside_the_training_range():
    comps = {rom: _random_arrays(rom, k) for k, rom in enumerate(ROMS)}
    comps["nose"]["x_min"][0], comps["nose"]["x_max"][0] = -1.0, 0.0  # depth of the nose tire point [m]
    rom = ground_rom_from_artifact(_artifact(comps), SETUP, neural_gears=True)
    st = new_ground_state(rom, 0.0, 14000.0)
    x, r = _airframe(depth=-2.2)
    for k in range(20):
        ground_frame(rom, st, k * 1e-3, x, r)
    assert st.outside[0] == 0
    x[2] = 1.0  # the airframe 1 m into the deck: the nose tire point far below it
    for k in range(20, 30):
        ground_frame(rom, st, k * 1e-3, x, r)
    assert st.outside[0] == 10 and st.first_outside_feature[0] == 0
    assert st.first_outside_t[0] == pytest.approx(0.020)


def test_a_malformed_neural_artifact_is_refused_clearly():
    comps = {rom: _random_arrays(rom, k) for k, rom in enumerate(ROMS)}
    del comps["arrest"]
    with pytest.raises(ArtifactError, match="no 'arrest' component"):
        ground_rom_from_artifact(_artifact(comps), SETUP)
    comps = {rom: _random_arrays(rom, k) for k, rom in enumerate(ROMS)}
    comps["nose"] = _random_arrays("arrest", 0)
    with pytest.raises(ArtifactError, match=r"'nose' \(a net of 10 inputs and 11 outputs in this version\): w_ih has shape"):
        ground_rom_from_artifact(_artifact(comps), SETUP)
    with pytest.raises(ArtifactError, match="geometry"):
        ground_rom_from_artifact(_artifact(meta={"provenance": {}}), SETUP)


def test_geometric_payout_is_the_rigid_pendant_payout_and_its_rate_the_derivative():
    """Centred throat dx past the wire: payout sqrt(dx^2 + l0^2) - l0; the rate is its time derivative."""
    from rom.features import arrest_features

    l0, throat_b = 16.5, np.array([-5.3, 0.0, 2.2])
    out = np.zeros(15)

    def features(t):
        x, r = _airframe(vx=60.0)
        x[0] = 40.0 + 60.0 * t
        arrest_features(x, r, np.array(GEOMETRY.pivot_b), throat_b, 0.0, 10.0, l0, 14000.0, out)
        return out.copy(), x[0] + throat_b[0] - 10.0

    f, dx = features(0.5)
    assert f[13] == pytest.approx(np.hypot(dx, l0) - l0, rel=1e-12)
    h = 1e-6
    assert f[14] == pytest.approx((features(0.5 + h)[0][13] - features(0.5 - h)[0][13]) / (2 * h), rel=1e-6)
    x, r = _airframe()
    arrest_features(x, r, np.array(GEOMETRY.pivot_b), throat_b, 0.0, 200.0, l0, 14000.0, out)  # short of the wire
    assert out[13] == 0.0 and out[14] == 0.0


def test_a_wire_is_caught_where_the_throat_crosses_it_on_the_deck_and_pulls_through_the_pivot():
    """Wire 1 (10 m) crossed with the deployed throat 0.3 m above the deck is flown over; wire 2
    (22 m) crossed with it on the deck is caught there. The cables then pull the throat aft and the
    hook passes the pull to the airframe at its pivot."""
    rom = ground_rom_from_artifact(_artifact(), SETUP)
    st = new_ground_state(rom, 0.0, 14000.0)
    x, r = _airframe(vx=60.0, depth=-2.5)  # throat 5.3 m behind and 2.2 m below the CG
    k = 0
    for cg_x in np.arange(14.0, 22.0, 0.06):  # across wire 1 in the air
        x[0] = cg_x
        ground_frame(rom, st, k * 1e-3, x, r)
        k += 1
    assert st.engaged[0] == 0 and st.next_wire[0] == 1 and st.hook.deck_N[0] == 0.0
    weight = np.array([0.0, 0.0, rom.hook.mass_kg * rom.hook.gravity_mps2])  # no pull, no deck: the hook's
    assert np.linalg.norm(st.component_wrench[3, :3] - weight) < 0.2 * weight[2]  # weight, settling on its stop
    x[2] = -2.2  # the throat on the deck
    for cg_x in np.arange(22.0, 27.3, 0.06):
        x[0] = cg_x
        ground_frame(rom, st, k * 1e-3, x, r)
        k += 1
        assert st.engaged[0] == 0
    x[0] = 27.32
    ground_frame(rom, st, k * 1e-3, x, r)
    assert st.engaged[0] == 1 and st.wire[0] == 1 and st.gear.wire_x[0] == 22.0
    for j in range(1, 200):
        x[0] = 27.32 + 0.06 * j
        ground_frame(rom, st, (k + j) * 1e-3, x, r)
    w = st.component_wrench[3]
    # The pull, with the hook's weight and its swing's d'Alembert force (0.1 kN of 436 kN here).
    assert w[0] < -1e4 and st.diag[DIAG["hook_load_N"]] == pytest.approx(np.linalg.norm(w[:3]), rel=1e-3)
    # Through the pivot: about it, only the hold-down damper's reaction (pitch) is left in a centred pull.
    about_pivot = w[3:] - np.cross(r @ np.array(GEOMETRY.pivot_b), w[:3])
    assert abs(about_pivot[0]) < 1e-6 * np.linalg.norm(w[3:]) and abs(about_pivot[2]) < 1e-6 * np.linalg.norm(w[3:])
    assert st.diag[DIAG["payout_m"]] > 0.0


def test_farther_ahead_of_the_wire_than_training_the_distance_is_held_at_the_farthest_seen():
    comps = {rom: _random_arrays(rom, k) for k, rom in enumerate(ROMS)}
    comps["arrest"]["x_min"][0], comps["arrest"]["x_max"][0] = -20.0, 0.0  # the monitor's range: -21 m to 1 m
    rom = ground_rom_from_artifact(_artifact(comps), SETUP)
    st = new_ground_state(rom, 0.0, 14000.0)
    x, r = _airframe(vx=60.0)
    x[0] = -40.0  # the pivot 53.5 m ahead of wire 1
    ground_frame(rom, st, 0.0, x, r)
    assert st.x_arrest[0] == -20.0 and st.outside[3] == 0
