"""The neural ROM's forward pass in numba (torch-free, allocation-free): rom/neural/network.py's map,
one frame at a time, with the normalisation folded in."""

from __future__ import annotations

from typing import NamedTuple

import math

import numpy as np
from numba import njit


class NeuralNet(NamedTuple):
    """Frozen weights (float64) and normalisation: inputs x_n = (x - x_mean) / x_std, outputs
    y = y_mean + y_std y_n."""
    w_ih: np.ndarray    # (3 H, n_in): reset, update, new gates (torch's order)
    w_hh: np.ndarray    # (3 H, H)
    b_ih: np.ndarray    # (3 H,)
    b_hh: np.ndarray    # (3 H,)
    w1: np.ndarray      # (width, H + n_in)
    b1: np.ndarray      # (width,)
    w2: np.ndarray      # (n_out, width)
    b2: np.ndarray      # (n_out,)
    x_mean: np.ndarray  # (n_in,)
    x_std: np.ndarray
    y_mean: np.ndarray  # (n_out,)
    y_std: np.ndarray


class NeuralScratch(NamedTuple):
    h: np.ndarray       # (H,) latent state
    xn: np.ndarray      # (n_in,)
    gi: np.ndarray      # (3 H,)
    gh: np.ndarray      # (3 H,)
    z1: np.ndarray      # (width,)


NET_ARRAYS = NeuralNet._fields


def net_from_arrays(arrays: dict) -> NeuralNet:
    return NeuralNet(*(np.ascontiguousarray(arrays[k], dtype=np.float64) for k in NET_ARRAYS))


def new_scratch(net: NeuralNet) -> NeuralScratch:
    hidden = net.w_hh.shape[1]
    return NeuralScratch(np.zeros(hidden), np.zeros(net.w_ih.shape[1]), np.zeros(3 * hidden), np.zeros(3 * hidden),
                         np.zeros(net.w1.shape[0]))


@njit(cache=True)
def _sigmoid(v):
    return 1.0 / (1.0 + math.exp(-v))


@njit(cache=True, fastmath=True)
def net_step(net, s, x, y):
    """One frame: advance the latent state s.h with the raw features x and write the raw outputs y."""
    w_ih, w_hh, w1, w2 = net.w_ih, net.w_hh, net.w1, net.w2
    xn, h, gi, gh, z1 = s.xn, s.h, s.gi, s.gh, s.z1
    n_in, hidden, width = w_ih.shape[1], w_hh.shape[1], w1.shape[0]
    for i in range(n_in):
        xn[i] = (x[i] - net.x_mean[i]) / net.x_std[i]
    for j in range(3 * hidden):
        a = net.b_ih[j]
        for i in range(n_in):
            a += w_ih[j, i] * xn[i]
        gi[j] = a
        b = net.b_hh[j]
        for i in range(hidden):
            b += w_hh[j, i] * h[i]
        gh[j] = b
    for j in range(hidden):
        r = _sigmoid(gi[j] + gh[j])
        z = _sigmoid(gi[hidden + j] + gh[hidden + j])
        n = math.tanh(gi[2 * hidden + j] + r * gh[2 * hidden + j])
        h[j] = (1.0 - z) * n + z * h[j]
    for j in range(width):
        a = net.b1[j]
        for i in range(hidden):
            a += w1[j, i] * h[i]
        for i in range(n_in):
            a += w1[j, hidden + i] * xn[i]
        z1[j] = math.tanh(a)
    for o in range(w2.shape[0]):
        a = net.b2[o]
        for j in range(width):
            a += w2[o, j] * z1[j]
        y[o] = net.y_mean[o] + net.y_std[o] * a


@njit(cache=True)
def net_rollout(net, s, xs, ys):
    """Frames xs (T, n_in) from the scratch's current state -> ys (T, n_out)."""
    for k in range(xs.shape[0]):
        net_step(net, s, xs[k], ys[k])
