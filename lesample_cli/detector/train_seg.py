"""Training the segmenter on the renders' instance masks (labels only), reproducibly.

Each step draws a batch of scenes and a square crop of each (the network is fully
convolutional, so it trains on crops and runs on the whole image), with colour noise, a
mirror, jittered height (depth noise) and, on 40 % of the samples, no depth at all: one
network for RGB-D and RGB. Loss: binary cross-entropy on the object map and on the core
depth (a soft target in [0, 1]).
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
import torch
from torch import nn

from lesample.detector.scenes import SegSet
from lesample.detector.segment import SegNet, Segmenter

NO_DEPTH = 0.4  # share of the samples trained without depth
THREADS = 2  # fixed, so a seed gives the same weights; the renders are done by then


def _batch(data: SegSet, cfg, gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    n, h, w = data.height.shape
    c = cfg.seg_crop
    idx = torch.randint(0, n, (cfg.seg_batch,), generator=gen).numpy()
    ys = (torch.randint(0, (h - c) // 2 + 1, (cfg.seg_batch,), generator=gen) * 2).numpy()
    xs = (torch.randint(0, (w - c) // 2 + 1, (cfg.seg_batch,), generator=gen) * 2).numpy()
    rgb = np.stack([data.rgb[i, y:y + c, x:x + c] for i, y, x in zip(idx, ys, xs)])
    height = np.stack([data.height[i, y:y + c, x:x + c] for i, y, x in zip(idx, ys, xs)])
    target = np.stack([data.target[i, :, y // 2:(y + c) // 2, x // 2:(x + c) // 2]
                       for i, y, x in zip(idx, ys, xs)])
    b = cfg.seg_batch
    x = torch.from_numpy(rgb).permute(0, 3, 1, 2).float() / 127.5 - 1.0
    gain = 1 + 0.12 * torch.randn(b, 3, 1, 1, generator=gen)
    offset = 0.10 * torch.randn(b, 1, 1, 1, generator=gen)
    x = (x * gain + offset + 0.03 * torch.randn(x.shape, generator=gen)).clamp(-1, 1)
    hgt = torch.from_numpy(height.astype(np.float32))[:, None]
    hgt = hgt * (1 + 0.05 * torch.randn(b, 1, 1, 1, generator=gen)) \
        + 0.02 * torch.randn(hgt.shape, generator=gen)
    depth = torch.from_numpy(data.has_depth[idx]) & (torch.rand(b, generator=gen) >= NO_DEPTH)
    depth = depth.float().view(b, 1, 1, 1)
    inp = torch.cat([x, hgt * depth, depth.expand(b, 1, c, c)], dim=1)
    tgt = torch.from_numpy(target).float() / 255.0
    flip = (torch.rand(b, generator=gen) < 0.5).view(b, 1, 1, 1)
    return torch.where(flip, inp.flip(3), inp), torch.where(flip, tgt.flip(3), tgt)


def train_segmenter(data: SegSet, cfg, log: Callable[[str], None] = print) -> Segmenter:
    threads = torch.get_num_threads()
    torch.set_num_threads(THREADS)
    try:
        return _train(data, cfg, log)
    finally:
        torch.set_num_threads(threads)


def _train(data: SegSet, cfg, log: Callable[[str], None]) -> Segmenter:
    gen = torch.Generator().manual_seed(cfg.seed + 1)
    net = SegNet(cfg.seg_width)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.seg_lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, cfg.seg_lr, total_steps=max(cfg.seg_steps, 1))
    loss_fn = nn.functional.binary_cross_entropy_with_logits
    tick, running = time.perf_counter(), 0.0
    net.train()
    for step in range(cfg.seg_steps):
        x, y = _batch(data, cfg, gen)
        loss = loss_fn(net(x), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        running += loss.item()
        if (step + 1) % max(1, cfg.seg_steps // 10) == 0:
            log(f"segmenter step {step + 1}/{cfg.seg_steps}: loss "
                f"{running / max(1, cfg.seg_steps // 10):.4f} ({time.perf_counter() - tick:.0f} s)")
            running = 0.0
    meta = {"seg_scenes": int(len(data.height)), "seg_steps": cfg.seg_steps,
            "seg_width": cfg.seg_width, "seg_batch": cfg.seg_batch, "seg_crop": cfg.seg_crop,
            "seg_seconds": round(time.perf_counter() - tick, 1)}
    return Segmenter(net.eval(), meta)
