"""The neural ground-load ROM in torch (training only; imported lazily): a latent recurrent model.

Per frame k, with the normalised interface features x_k: h_k = GRU(x_k, h_{k-1}) (the latent state,
zero at the start, before any contact) and y_k = W2 tanh(W1 [h_k; x_k] + b1) + b2, the normalised
outputs (wrench and diagnostics). rom/neural/runtime.py is the same map in numba.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

WEIGHTS = ("w_ih", "w_hh", "b_ih", "b_hh", "w1", "b1", "w2", "b2")


class LatentGRU(nn.Module):
    def __init__(self, n_in: int, n_out: int, hidden: int, width: int):
        super().__init__()
        self.gru = nn.GRU(n_in, hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden + n_in, width), nn.Tanh(), nn.Linear(width, n_out))

    def forward(self, x: torch.Tensor, h0: torch.Tensor | None = None):
        """x (batch, frames, n_in) -> (y (batch, frames, n_out), h at the last frame (1, batch, hidden))."""
        hs, h = self.gru(x, h0)
        return self.head(torch.cat([hs, x], dim=-1)), h

    def export(self) -> dict:
        """The weights as float64 numpy arrays, named as the runtime reads them (WEIGHTS)."""
        g, l1, l2 = self.gru, self.head[0], self.head[2]
        arrays = (g.weight_ih_l0, g.weight_hh_l0, g.bias_ih_l0, g.bias_hh_l0, l1.weight, l1.bias, l2.weight, l2.bias)
        return {k: a.detach().to(torch.float64).numpy().copy() for k, a in zip(WEIGHTS, arrays)}

    @staticmethod
    def from_arrays(arrays: dict) -> "LatentGRU":
        """The torch module of exported weights (float64), for checks against the runtime."""
        hidden, n_in = arrays["w_hh"].shape[1], arrays["w_ih"].shape[1]
        net = LatentGRU(n_in, arrays["w2"].shape[0], hidden, arrays["w1"].shape[0]).to(torch.float64)
        g, l1, l2 = net.gru, net.head[0], net.head[2]
        with torch.no_grad():
            for k, p in zip(WEIGHTS, (g.weight_ih_l0, g.weight_hh_l0, g.bias_ih_l0, g.bias_hh_l0, l1.weight, l1.bias,
                                      l2.weight, l2.bias)):
                p.copy_(torch.from_numpy(np.asarray(arrays[k], dtype=np.float64)))
        return net
