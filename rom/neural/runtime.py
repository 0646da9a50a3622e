"""The neural ROM's forward pass in numba (torch-free, allocation-free): rom/neural/network.py's map,
one frame at a time.

Layout for speed: every weight matrix is stored transposed (input-major), so each product is a run
of axpys over a contiguous row that the compiler vectorises, and tanh (and the sigmoid through it)
is evaluated in arithmetic alone (`tanh_arith`), which vectorises too, where the library's tanh and
exp are one call per element. NumPy's error model: Python's checks every division for zero, and
the branch stops the vectorisation. The weights, biases and the latent state are float32, the
precision torch trained them in: twice the lanes per vector instruction, about half the time of a
float64 pass. The normalisation and the outputs stay float64. Same map as torch (float64) to 1e-5 of
the outputs (tested)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

# The arrays an artifact stores per net (rom/neural/network.py WEIGHTS, then the normalisation).
NET_ARRAYS = ("w_ih", "w_hh", "b_ih", "b_hh", "w1", "b1", "w2", "b2", "x_mean", "x_std", "y_mean", "y_std")


class NeuralNet(NamedTuple):
    """Frozen weights and biases (float32), transposed, and normalisation (float64): inputs
    x_n = (x - x_mean) / x_std, outputs y = y_mean + y_std y_n. H hidden, `width` head units."""
    wt_ih: np.ndarray   # (n_in, 3 H): reset, update, new gates (torch's order)
    wt_hh: np.ndarray   # (H, 3 H)
    b_ih: np.ndarray    # (3 H,)
    b_hh: np.ndarray    # (3 H,)
    wt1_h: np.ndarray   # (H, width): the head's first layer on h
    wt1_x: np.ndarray   # (n_in, width): ... and on x_n
    b1: np.ndarray      # (width,)
    wt2: np.ndarray     # (width, n_out)
    b2: np.ndarray      # (n_out,)
    x_mean: np.ndarray  # (n_in,)
    x_std: np.ndarray
    y_mean: np.ndarray  # (n_out,)
    y_std: np.ndarray


class NeuralScratch(NamedTuple):
    """Mutable, in the weights' precision."""
    h: np.ndarray       # (H,) latent state
    xn: np.ndarray      # (n_in,)
    gi: np.ndarray      # (3 H,)
    gh: np.ndarray      # (3 H,)
    z1: np.ndarray      # (width,)


def net_array_errors(arrays: dict, n_in: int, n_out: int) -> list[str]:
    """What is wrong with a net's arrays (NET_ARRAYS and the envelope x_min, x_max) for n_in inputs
    and n_out outputs: each array's shape against the GRU's (hidden H from w_hh, head width M from
    b1), and every value finite, the standard deviations positive. Empty: nothing."""
    a = {k: np.asarray(v) for k, v in arrays.items()}
    if a.get("w_hh") is None or a["w_hh"].ndim != 2 or a.get("b1") is None or a["b1"].ndim != 1:
        return ["w_hh must be a matrix and b1 a vector"]
    h, m = a["w_hh"].shape[1], a["b1"].shape[0]
    want = {"w_ih": (3 * h, n_in), "w_hh": (3 * h, h), "b_ih": (3 * h,), "b_hh": (3 * h,), "w1": (m, h + n_in),
            "b1": (m,), "w2": (n_out, m), "b2": (n_out,), "x_mean": (n_in,), "x_std": (n_in,), "y_mean": (n_out,),
            "y_std": (n_out,), "x_min": (n_in,), "x_max": (n_in,)}
    errors = [f"{k} has shape {a[k].shape}; expected {shape}" for k, shape in want.items() if a[k].shape != shape]
    if errors:
        return errors
    errors = [f"{k} holds values that are not finite" for k in want if not np.all(np.isfinite(a[k]))]
    errors += [f"{k} holds values <= 0" for k in ("x_std", "y_std") if not np.all(a[k] > 0.0)]
    if np.any(a["x_min"] > a["x_max"]):
        errors.append("x_min exceeds x_max")
    return errors


def net_from_arrays(arrays: dict) -> NeuralNet:
    """The runtime net of an artifact's arrays (NET_ARRAYS, torch's layout)."""
    a = {k: np.asarray(arrays[k], dtype=np.float64) for k in NET_ARRAYS}
    hidden = a["w_hh"].shape[1]

    def c(v, dtype=np.float32):
        return np.ascontiguousarray(v, dtype=dtype)
    return NeuralNet(c(a["w_ih"].T), c(a["w_hh"].T), c(a["b_ih"]), c(a["b_hh"]), c(a["w1"][:, :hidden].T),
                     c(a["w1"][:, hidden:].T), c(a["b1"]), c(a["w2"].T), c(a["b2"]), c(a["x_mean"], np.float64),
                     c(a["x_std"], np.float64), c(a["y_mean"], np.float64), c(a["y_std"], np.float64))


def new_scratch(net: NeuralNet) -> NeuralScratch:
    hidden = net.wt_hh.shape[0]
    f = net.wt_hh.dtype  # the weights' precision (float32 from net_from_arrays)
    return NeuralScratch(np.zeros(hidden, f), np.zeros(net.wt_ih.shape[0], f), np.zeros(3 * hidden, f),
                         np.zeros(3 * hidden, f), np.zeros(net.b1.shape[0], f))


TANH_CLAMP = 19.0  # |v| beyond which tanh(v) is 1 in float64 (1 - tanh(19) = 6e-17)


@njit(cache=True, fastmath=True, inline="always", error_model="numpy")
def tanh_arith(v):
    """tanh(v) by arithmetic alone, to ~1e-15 relative: the [7/6] Pade approximant (Lambert's
    continued fraction) at v / 32, then five doublings tanh(2a) = 2 t / (1 + t^2), carried as a
    numerator and a denominator (one division in all). Each doubling keeps the relative error."""
    x = min(max(v, -TANH_CLAMP), TANH_CLAMP) * 0.03125
    y = x * x
    n = x * (1.0 + y * (17325.0 / 135135.0 + y * (378.0 / 135135.0 + y / 135135.0)))
    d = 1.0 + y * (62370.0 / 135135.0 + y * (3150.0 / 135135.0 + y * (28.0 / 135135.0)))
    for _ in range(5):
        n, d = 2.0 * n * d, d * d + n * n
    return n / d


@njit(cache=True, fastmath=True, inline="always")
def _axpy_rows(wt, v, out):
    """out += wt^T v, wt (len(v), len(out)), four rows a pass: each pass loads and stores out
    once (the passes were store-bound: 30 % less time than row by row, measured)."""
    n, i = wt.shape[0], 0
    while i + 4 <= n:
        v0, v1, v2, v3 = v[i], v[i + 1], v[i + 2], v[i + 3]
        w0, w1, w2, w3 = wt[i], wt[i + 1], wt[i + 2], wt[i + 3]
        for j in range(wt.shape[1]):
            out[j] += w0[j] * v0 + w1[j] * v1 + w2[j] * v2 + w3[j] * v3
        i += 4
    while i < n:
        vi, wi = v[i], wt[i]
        for j in range(wt.shape[1]):
            out[j] += wi[j] * vi
        i += 1


@njit(cache=True, fastmath=True, error_model="numpy")
def net_step(net, s, x, y):
    """One frame: advance the latent state s.h with the raw features x and write the raw outputs y."""
    xn, h, gi, gh, z1 = s.xn, s.h, s.gi, s.gh, s.z1
    hidden, width, n_out = net.wt_hh.shape[0], net.b1.shape[0], net.b2.shape[0]
    for i in range(xn.shape[0]):
        xn[i] = (x[i] - net.x_mean[i]) / net.x_std[i]
    gi[:] = net.b_ih
    gh[:] = net.b_hh
    _axpy_rows(net.wt_ih, xn, gi)
    _axpy_rows(net.wt_hh, h, gh)
    for j in range(hidden):
        r = 0.5 + 0.5 * tanh_arith(0.5 * (gi[j] + gh[j]))  # sigmoid(v) = (1 + tanh(v / 2)) / 2
        z = 0.5 + 0.5 * tanh_arith(0.5 * (gi[hidden + j] + gh[hidden + j]))
        n = tanh_arith(gi[2 * hidden + j] + r * gh[2 * hidden + j])
        h[j] = (1.0 - z) * n + z * h[j]
    z1[:] = net.b1
    _axpy_rows(net.wt1_h, h, z1)
    _axpy_rows(net.wt1_x, xn, z1)
    for j in range(width):
        z1[j] = tanh_arith(z1[j])
    y[:n_out] = net.b2
    _axpy_rows(net.wt2, z1, y)
    for o in range(n_out):
        y[o] = net.y_mean[o] + net.y_std[o] * y[o]


@njit(cache=True)
def net_rollout(net, s, xs, ys):
    """Frames xs (T, n_in) from the scratch's current state -> ys (T, n_out)."""
    for k in range(xs.shape[0]):
        net_step(net, s, xs[k], ys[k])
