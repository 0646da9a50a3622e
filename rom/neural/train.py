"""Training of the neural ground-load ROMs (torch, offline): one LatentGRU per ROM (features.ROMS)
on the dataset's sequences, with the whole-sequence rollout loss: the latent state runs free from
the start of each run (it never sees the full-order outputs), truncated back-propagation over
chunks, Adam with a cosine learning-rate decay, fixed seeds."""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from ..features import INPUTS, OUTPUTS, ROMS
from ..sequences import TrainingSet

# Per ROM: latent size, head width.
SIZES = {"nose": (24, 48), "main": (24, 48), "arrest": (48, 64)}
CHUNK_FRAMES = 256
INPUT_NOISE = 0.01  # std of the noise on the normalised inputs (robustness to the closed loop's own errors)
PARALLEL_BATCH = 16  # chunks per optimiser step in the parallel epochs
SEQUENTIAL_SHARE = 0.1


def _step(opt, net, pred, target, mask) -> float:
    """One Adam step on the masked mean squared error of the normalised outputs; returns the loss."""
    import torch

    loss = (((pred - target) ** 2).mean(dim=-1) * mask).sum() / mask.sum().clamp(min=1.0)
    opt.zero_grad()
    loss.backward()
    torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
    opt.step()
    return float(loss.detach())


def _normalisation(arrays: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    allrows = np.concatenate(arrays)
    mean, std = allrows.mean(axis=0), allrows.std(axis=0)
    return mean, np.where(std > 1e-9 * (1.0 + np.abs(mean)), std, 1.0)


def _padded(seqs, attr: str, mean, std) -> tuple[np.ndarray, np.ndarray]:
    n = max(len(s.t_s) for s in seqs)
    out = np.zeros((len(seqs), n, mean.size), dtype=np.float32)
    mask = np.zeros((len(seqs), n), dtype=np.float32)
    for b, s in enumerate(seqs):
        a = (getattr(s, attr) - mean) / std
        out[b, :len(a)] = a
        out[b, len(a):] = a[-1]
        mask[b, :len(a)] = 1.0
    return out, mask


def train_rom(rom: str, seqs: list, epochs: int, seed: int, lr: float = 3e-3, progress=None) -> tuple[dict, dict]:
    """Train one ROM; returns (arrays for the artifact: weights and normalisation, training record)."""
    import torch

    from .network import LatentGRU

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    x_mean, x_std = _normalisation([s.inputs for s in seqs])
    y_mean, y_std = _normalisation([s.outputs for s in seqs])
    x, mask = _padded(seqs, "inputs", x_mean, x_std)
    y, _ = _padded(seqs, "outputs", y_mean, y_std)
    mt = torch.from_numpy(mask)
    hidden, width = SIZES[rom]
    net = LatentGRU(len(INPUTS[rom]), len(OUTPUTS[rom]), hidden, width)
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    n_chunks = math.ceil(x.shape[1] / CHUNK_FRAMES)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=epochs, eta_min=lr * 0.02)
    t0 = time.perf_counter()
    history = []
    # Chunks of every run side by side, each started from the latent state the previous chunk ended
    # in at the last pass (stored, detached): 256 frames deep instead of a whole run; the last
    # SEQUENTIAL_SHARE of the epochs run the chunks in order (exact truncated back-propagation).
    b, n_frames = x.shape[0], n_chunks * CHUNK_FRAMES
    pad = n_frames - x.shape[1]
    xc = torch.from_numpy(np.pad(x, ((0, 0), (0, pad), (0, 0)), mode="edge").reshape(b * n_chunks, CHUNK_FRAMES, -1))
    yc = torch.from_numpy(np.pad(y, ((0, 0), (0, pad), (0, 0)), mode="edge").reshape(b * n_chunks, CHUNK_FRAMES, -1))
    mc = torch.from_numpy(np.pad(mask, ((0, 0), (0, pad))).reshape(b * n_chunks, CHUNK_FRAMES))
    h_end = torch.zeros(1, b * n_chunks, hidden)
    first = torch.arange(b * n_chunks) % n_chunks == 0
    sequential_from = int(epochs * (1.0 - SEQUENTIAL_SHARE))
    for epoch in range(epochs):
        noise = torch.from_numpy(rng.standard_normal(xc.shape).astype(np.float32) * INPUT_NOISE)
        total = 0.0
        if epoch < sequential_from:
            h0 = torch.roll(h_end, 1, dims=1)
            h0[:, first] = 0.0
            for idx in torch.from_numpy(rng.permutation(b * n_chunks)).split(PARALLEL_BATCH):
                pred, h_last = net(xc[idx] + noise[idx], h0[:, idx])
                loss = _step(opt, net, pred, yc[idx], mc[idx])
                h_end[:, idx] = h_last.detach()
                total += loss * float(mc[idx].sum())
        else:
            h = torch.zeros(1, b, hidden)
            for c in range(n_chunks):
                idx = torch.arange(b) * n_chunks + c
                pred, h = net(xc[idx] + noise[idx], h)
                total += _step(opt, net, pred, yc[idx], mc[idx]) * float(mc[idx].sum())
                h = h.detach()
        sched.step()
        history.append(total / float(mt.sum()))
        if progress is not None:
            progress(rom, epoch + 1, epochs, history[-1])
    arrays = net.export()
    arrays.update(x_mean=x_mean, x_std=x_std, y_mean=y_mean, y_std=y_std,
                  x_min=np.min([s.inputs.min(axis=0) for s in seqs], axis=0),
                  x_max=np.max([s.inputs.max(axis=0) for s in seqs], axis=0))
    record = {"sequences": len(seqs), "frames": int(mask.sum()), "epochs": epochs, "hidden": hidden, "width": width,
              "parameters": int(sum(p.numel() for p in net.parameters())), "final_loss": history[-1],
              "train_s": time.perf_counter() - t0, "seed": seed, "learning_rate": lr, "chunk_frames": CHUNK_FRAMES,
              "input_noise": INPUT_NOISE}
    return arrays, record


def _report_tenths(rom: str, epoch: int, epochs: int, loss: float) -> None:
    """A worker's progress on stderr, every tenth of its epochs."""
    if epoch == epochs or epoch % max(1, epochs // 10) == 0:
        print(f"{rom}: epoch {epoch}/{epochs}, loss {loss:.4g}", file=sys.stderr, flush=True)


def _train_one(args) -> tuple[dict, dict]:
    import torch

    torch.set_num_threads(1)
    rom, seqs, epochs, seed, report = args
    return train_rom(rom, seqs, epochs, seed, progress=_report_tenths if report else None)


def train_neural(ts: TrainingSet, epochs: int, seed: int, workers: int = 1, progress=None) -> tuple[dict, dict]:
    """Every ROM of the set: (components {rom: arrays}, {rom: training record}). Each ROM has its own
    seed (seed + its index), so the result does not depend on `workers` (parallel processes, one
    thread each; each then reports its progress on stderr every tenth of its epochs, and `progress`
    hears of each ROM as it finishes, as epoch = epochs)."""
    for rom in ROMS:
        if not ts.sequences[rom]:
            raise ValueError(f"the dataset has no runs for the {rom} ROM")
    jobs = [(rom, ts.sequences[rom], epochs, seed + k, progress is not None) for k, rom in enumerate(ROMS)]
    if workers <= 1:
        results = [train_rom(*job[:4], progress=progress) for job in jobs]
    else:
        from concurrent.futures import ProcessPoolExecutor
        import multiprocessing as mp

        with ProcessPoolExecutor(min(workers, len(jobs)), mp_context=mp.get_context("spawn")) as pool:
            # The costliest ROM first (frames x latent width squared), so it is not left for last.
            cost = {job[0]: sum(len(s.inputs) for s in job[1]) * SIZES[job[0]][0] ** 2 for job in jobs}
            futures = {job[0]: pool.submit(_train_one, job) for job in sorted(jobs, key=lambda j: -cost[j[0]])}
            results = []
            for job in jobs:
                results.append(futures[job[0]].result())
                if progress is not None:
                    progress(job[0], epochs, epochs, results[-1][1]["final_loss"])
    return ({rom: res[0] for rom, res in zip(ROMS, results)}, {rom: res[1] for rom, res in zip(ROMS, results)})
