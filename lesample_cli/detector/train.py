"""Training the crop classifier from the project's own renders, reproducibly from a seed.

Rendering is split into fixed chunks of scenes, rendered by worker processes (each scene has
its own seed, so the result does not depend on the number of workers); training runs on a
fixed number of torch threads with deterministic algorithms, so a seed gives the same weights.
Confidences are calibrated by one temperature fitted on the validation renders (Guo et al.,
2017, "On calibration of modern neural networks").
"""

from __future__ import annotations

import multiprocessing
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch
from torch import nn

from lesample.core.catalogue import default_catalogue
from lesample.detector import data
from lesample.detector.net import Classifier, CropNet, to_tensors

CHUNK = 100  # scenes per rendering job
THREADS = 2


@dataclass(frozen=True)
class TrainConfig:
    seed: int = 0
    train_scenes: int = 2500
    val_scenes: int = 250
    epochs: int = 10
    batch: int = 128
    lr: float = 3e-3
    workers: int = 2


def _render_chunk(job: tuple[str, int, int, int]) -> data.Dataset:
    split, start, count, seed = job
    return data.render_split(split, count, seed, start=start)


def render(split: str, n_scenes: int, seed: int, workers: int) -> data.Dataset:
    jobs = [(split, s, min(CHUNK, n_scenes - s), seed) for s in range(0, n_scenes, CHUNK)]
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            parts = pool.map(_render_chunk, jobs)
    else:
        parts = [_render_chunk(j) for j in jobs]
    return data.Dataset(*(np.concatenate([getattr(p, f) for p in parts])
                          for f in ("patches", "features", "labels", "pixels")))


def augment(x: torch.Tensor, f: torch.Tensor, gen: torch.Generator):
    """Colour noise (gain, offset, pixel noise), mirror, a small shift, a random occluding
    rectangle; size features jittered by a few percent."""
    n = x.shape[0]
    rgb, mask = x[:, :3], x[:, 3:]
    gain = 1 + 0.12 * torch.randn(n, 3, 1, 1, generator=gen)
    offset = 0.10 * torch.randn(n, 1, 1, 1, generator=gen)
    rgb = (rgb * gain + offset + 0.04 * torch.randn(rgb.shape, generator=gen)).clamp(-1, 1)
    x = torch.cat([rgb, mask], dim=1)
    flip = (torch.rand(n, generator=gen) < 0.5).view(n, 1, 1, 1)
    x = torch.where(flip, x.flip(3), x)
    dy, dx = (int(v) for v in torch.randint(-3, 4, (2,), generator=gen))
    x = torch.roll(x, (dy, dx), dims=(2, 3))
    side, cut = x.shape[2], x.shape[2] // 3
    corner = torch.randint(0, side - cut, (n, 2, 1), generator=gen)
    span = torch.arange(side).view(1, 1, side)
    inside = (span >= corner) & (span < corner + cut)  # (n, 2, side): rows, columns
    hole = inside[:, 0, :, None] & inside[:, 1, None, :]
    hole &= (torch.rand(n, generator=gen) < 0.3).view(n, 1, 1)
    x = x.masked_fill(hole[:, None], -1.0)
    return x, f * (1 + 0.05 * torch.randn(f.shape, generator=gen))


def fit_temperature(logits: torch.Tensor, labels: torch.Tensor) -> float:
    """The temperature minimising the validation negative log-likelihood (a 1-D search)."""
    grid = torch.exp(torch.linspace(np.log(0.3), np.log(5.0), 200))
    nll = [nn.functional.cross_entropy(logits / t, labels).item() for t in grid]
    return float(grid[int(np.argmin(nll))])


def _epoch(net, opt, sched, x, f, y, cfg, gen) -> float:
    net.train()
    order = torch.randperm(len(y), generator=gen)
    total = 0.0
    for start in range(0, len(y), cfg.batch):
        idx = order[start:start + cfg.batch]
        xb, fb = augment(x[idx].clone(), f[idx], gen)
        loss = nn.functional.cross_entropy(net(xb, fb), y[idx])
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        total += loss.item() * len(idx)
    return total / len(y)


def train(cfg: TrainConfig, log: Callable[[str], None] = print) -> Classifier:
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(THREADS)
    torch.use_deterministic_algorithms(True)
    classes = default_catalogue().names
    tick = time.perf_counter()
    train_set = render("train", cfg.train_scenes, cfg.seed, cfg.workers)
    val_set = render("val", cfg.val_scenes, cfg.seed, cfg.workers)
    log(f"rendered {len(train_set.labels)} training and {len(val_set.labels)} validation crops "
        f"in {time.perf_counter() - tick:.0f} s")
    x, f = to_tensors(train_set.patches, train_set.features)
    y = torch.from_numpy(train_set.labels)
    net = CropNet(len(classes))
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=1e-4)
    steps = cfg.epochs * -(-len(y) // cfg.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, cfg.lr, total_steps=max(steps, 1))
    gen = torch.Generator().manual_seed(cfg.seed)
    for epoch in range(cfg.epochs):
        loss = _epoch(net, opt, sched, x, f, y, cfg, gen)
        log(f"epoch {epoch + 1}/{cfg.epochs}: loss {loss:.4f} ({time.perf_counter() - tick:.0f} s)")
    net.eval()
    with torch.no_grad():
        logits = net(*to_tensors(val_set.patches, val_set.features))
    labels = torch.from_numpy(val_set.labels)
    temperature = fit_temperature(logits, labels)
    accuracy = float((logits.argmax(1) == labels).float().mean())
    log(f"validation accuracy {accuracy:.4f}, temperature {temperature:.3f}")
    meta = {"seed": cfg.seed, "train_scenes": cfg.train_scenes, "val_scenes": cfg.val_scenes,
            "epochs": cfg.epochs, "train_crops": int(len(y)), "val_accuracy": round(accuracy, 4),
            "train_seconds": round(time.perf_counter() - tick, 1), "torch": str(torch.__version__)}
    return Classifier(net, classes, temperature, meta)
