"""Training the segmenter on the renders' instance masks (labels only), reproducibly.

Each step draws a batch of scenes and a square crop of each (the network is fully
convolutional, so it trains on crops and runs on the whole image), with colour noise, a
mirror, jittered height (depth noise) and, on 40 % of the samples, no depth at all: one
network for RGB-D and RGB. Loss: binary cross-entropy on the object map and on the core
depth (a soft target in [0, 1]), Huber on the votes for each pixel's instance centre and,
for a network with class maps, cross-entropy on each object pixel's class. On a
CPU with native bfloat16 the forward pass runs in bfloat16 autocast (the loss, the optimiser
and the weights stay float32).
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch
from torch import nn

from lesample.detector.scenes import SegSet
from lesample.detector.heights import steps_along_rows
from lesample.detector.segment import Segmenter, vote_norm
from lesample.detector.segnet import BF16, FLOAT32, IN_CHANNELS, SegNet, native_bf16

NO_DEPTH = 0.4  # share of the samples trained without depth
VOTE_WEIGHT = 0.25  # of the votes' loss (Huber, on object pixels) beside the maps' BCE
# of the class maps' cross-entropy (on object pixels): in short trainings 0.5 took the
# network's room from the other maps (validation F1 with depth 0.86 -> 0.74); 0.05 did not
CLASS_WEIGHT = 0.05
THREADS = 2  # fixed, so a seed gives the same weights; the renders are done by then


BANK_MARGIN = 64  # the noise bank is this much larger than a crop: its offsets


@dataclass(frozen=True)
class NoiseBank:
    """Pixel noise for colour (0.03) and height (0.02 dm), drawn once: each crop takes it at
    its own random offset (drawing fresh full-resolution noise for every crop took longer
    than the network's step). Kept mirrored too, for the mirrored crops."""

    rgb: torch.Tensor  # (side, side, 3)
    height: torch.Tensor  # (side, side)

    @functools.cached_property
    def mirrored(self) -> tuple[torch.Tensor, torch.Tensor]:
        return self.rgb.flip(1).contiguous(), self.height.flip(1).contiguous()

    def at(self, dy: int, dx: int, c: int, mirror: bool) -> tuple[torch.Tensor, torch.Tensor]:
        """The c x c noise at offset (dy, dx), mirrored as the crop that takes it."""
        if not mirror:
            return self.rgb[dy:dy + c, dx:dx + c], self.height[dy:dy + c, dx:dx + c]
        rgb, height = self.mirrored
        x0 = rgb.shape[1] - dx - c  # the mirror of columns dx .. dx + c - 1
        return rgb[dy:dy + c, x0:x0 + c], height[dy:dy + c, x0:x0 + c]


def noise_bank(cfg, gen: torch.Generator) -> NoiseBank:
    side = cfg.seg_crop + BANK_MARGIN
    return NoiseBank(0.03 * torch.randn(side, side, 3, generator=gen),
                     0.02 * torch.randn(side, side, generator=gen))


def _batch(data: SegSet, cfg, gen: torch.Generator,
           bank: NoiseBank) -> tuple[torch.Tensor, torch.Tensor]:
    """A batch of augmented crops, (B, 6, c, c) in channels-last memory, and their targets
    (B, 5, c/k, c/k): object, core, the two votes and 1 + the class index (0 off the items).
    Colour gain per channel, an offset and pixel noise; height scaled by a few percent and
    noise (its steps found on the clean height); no depth at all on a share; mirrored on
    half. A mirrored crop is cut mirrored (every operation after the cut is per pixel, and
    the steps are symmetric), so no batch-wide flip follows: the same batch, bit for bit, as
    flipping at the end (as until 2026-12-18), in 0.86 of its time."""
    n, h, w = data.height.shape
    b, c, k = cfg.seg_batch, cfg.seg_crop, cfg.seg_scale  # a crop starts on an output pixel
    idx = torch.randint(0, n, (b,), generator=gen).numpy()
    ys = (torch.randint(0, (h - c) // k + 1, (b,), generator=gen) * k).numpy()
    xs = (torch.randint(0, (w - c) // k + 1, (b,), generator=gen) * k).numpy()
    at = torch.randint(0, BANK_MARGIN + 1, (b, 2), generator=gen).numpy()
    gain = 1 + 0.12 * torch.randn(b, 1, 1, 3, generator=gen)
    offset = 0.10 * torch.randn(b, 1, 1, 1, generator=gen)
    scale = 1 + 0.05 * torch.randn(b, 1, 1, generator=gen)
    depth = torch.from_numpy(data.has_depth[idx]) & (torch.rand(b, generator=gen) >= NO_DEPTH)
    mirror = (torch.rand(b, generator=gen) < 0.5).numpy()
    cut = [(i, slice(y, y + c), _columns(x, c, m)) for i, y, x, m in zip(idx, ys, xs, mirror)]
    rgb = torch.from_numpy(np.stack([data.rgb[i, r, q] for i, r, q in cut])).float()
    rgb.mul_(gain / 127.5).add_(offset - gain)  # (v / 127.5 - 1) * gain + offset
    hgt = torch.from_numpy(np.stack([data.height[i, r, q] for i, r, q in cut])).float()
    steps = crops_steps(np.stack([data.steps[i, r, q] for i, r, q in cut]), hgt.numpy())
    hgt.mul_(scale)
    for j, (dy, dx) in enumerate(at):
        noise_rgb, noise_height = bank.at(int(dy), int(dx), c, bool(mirror[j]))
        rgb[j].add_(noise_rgb)
        hgt[j].add_(noise_height)
    inp = torch.empty(b, c, c, IN_CHANNELS)
    torch.clamp(rgb, -1, 1, out=inp[..., :3])
    on = depth.float().view(b, 1, 1)
    torch.mul(hgt, on, out=inp[..., 3])
    inp[..., 4] = on
    torch.mul(torch.from_numpy(steps), on, out=inp[..., 5])
    window = [(i, slice(y // k, (y + c) // k), _columns(x // k, c // k, m))
              for i, y, x, m in zip(idx, ys, xs, mirror)]
    tgt = torch.from_numpy(np.stack([data.target[i, :, r, q] for i, r, q in window]))
    tgt = tgt.float() / 255.0
    votes = torch.from_numpy(np.stack([data.votes[i, :, r, q] for i, r, q in window])).float()
    votes[torch.from_numpy(mirror), 1] *= -1  # mirrored, a vote to the right points left
    kinds = torch.from_numpy(np.stack([data.classes[i, None, r, q] for i, r, q in window])).float()
    # (B, 6, c, c) viewed over channels-last memory; (B, 5, c/k, c/k)
    return inp.permute(0, 3, 1, 2), torch.cat([tgt, votes / vote_norm(k), kinds], 1)


def _columns(x: int, c: int, mirror: bool) -> slice:
    """Columns x .. x + c - 1, right to left when mirrored."""
    return slice(x + c - 1, x - 1 if x else None, -1) if mirror else slice(x, x + c)


def crops_steps(packed: np.ndarray, crops: np.ndarray) -> np.ndarray:
    """``height_steps`` of each of a batch of crops (B, c, c), from the steps across and down
    of the scenes they are cut from (``SegSet.steps``, found once per scene; ``packed``, cut
    as the crops): the same inside, and along each crop's border, where a step is judged
    against the rise beside it within the crop, found again from the crop's first and last
    four rows and columns. Bit for bit ``height_steps``, mirrored crops too
    (``test_steps_found_once_per_scene_are_each_crops_own``)."""
    c = crops.shape[1]
    out = (packed != 0).astype(np.float32)  # across or down, away from the border
    left = steps_along_rows(crops[:, :, :4])[:, :, :2]
    right = steps_along_rows(crops[:, :, -4:])[:, :, -2:]
    top = steps_along_rows(crops[:, :4].swapaxes(1, 2)).swapaxes(1, 2)[:, :2]
    bottom = steps_along_rows(crops[:, -4:].swapaxes(1, 2)).swapaxes(1, 2)[:, -2:]
    for rows, down in ((slice(0, 2), top), (slice(c - 2, c), bottom)):
        across = (packed[:, rows] & 1).astype(np.float32)
        across[:, :, :2] = left[:, rows]
        across[:, :, -2:] = right[:, rows]
        out[:, rows] = np.maximum(across, down)
    mid = slice(2, c - 2)
    out[:, mid, :2] = np.maximum(left[:, mid], packed[:, mid, :2] >> 1)
    out[:, mid, -2:] = np.maximum(right[:, mid], packed[:, mid, -2:] >> 1)
    return out


def seg_loss(out: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Binary cross-entropy on the object and core maps; Huber on the votes and, with class
    maps (outputs beyond 4), cross-entropy on the class, both over the object pixels only
    (elsewhere a vote or a class means nothing)."""
    maps = nn.functional.binary_cross_entropy_with_logits(out[:, :2], target[:, :2])
    on = target[:, :1] > 0.5
    votes = nn.functional.huber_loss(out[:, 2:4], target[:, 2:4], reduction="none", delta=1.0)
    loss = maps + VOTE_WEIGHT * (votes * on).sum() / (2 * on.sum()).clamp(min=1)
    if out.shape[1] > 4:
        kind = (target[:, 4].long() - 1).clamp(min=0)
        ce = nn.functional.cross_entropy(out[:, 4:], kind, reduction="none")
        loss = loss + CLASS_WEIGHT * (ce * on[:, 0]).sum() / on.sum().clamp(min=1)
    return loss


def train_step(net: SegNet, opt: torch.optim.Optimizer, x: torch.Tensor, y: torch.Tensor,
               bf16: bool) -> torch.Tensor:
    """One optimiser step on a batch (the forward pass in bfloat16 autocast when ``bf16``);
    the loss."""
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        out = net(x)
    loss = seg_loss(out.float(), y)
    opt.zero_grad()
    loss.backward()
    opt.step()
    return loss


def train_segmenter(data: SegSet, cfg, log: Callable[[str], None] = print,
                    classes: int = 0) -> Segmenter:
    """A trained segmenter; with ``classes`` > 0 it also maps each pixel's class."""
    threads = torch.get_num_threads()
    torch.set_num_threads(THREADS)
    try:
        return _train(data, cfg, log, classes)
    finally:
        torch.set_num_threads(threads)


def _train(data: SegSet, cfg, log: Callable[[str], None], classes: int) -> Segmenter:
    gen = torch.Generator().manual_seed(cfg.seed + 1)
    bf16 = native_bf16()
    layout = torch.channels_last
    net = SegNet(cfg.seg_width, outputs=4 + classes, scale=cfg.seg_scale) \
        .to(memory_format=layout)
    bank = noise_bank(cfg, gen)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.seg_lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, cfg.seg_lr, total_steps=max(cfg.seg_steps, 1))
    tick, running = time.perf_counter(), 0.0
    net.train()
    for step in range(cfg.seg_steps):
        loss = train_step(net, opt, *_batch(data, cfg, gen, bank), bf16)
        sched.step()
        running += loss.item()
        if (step + 1) % max(1, cfg.seg_steps // 10) == 0:
            log(f"segmenter step {step + 1}/{cfg.seg_steps}: loss "
                f"{running / max(1, cfg.seg_steps // 10):.4f} ({time.perf_counter() - tick:.0f} s)")
            running = 0.0
    meta = {"seg_scenes": int(len(data.height)), "seg_steps": cfg.seg_steps,
            "seg_width": cfg.seg_width, "seg_scale": cfg.seg_scale, "seg_batch": cfg.seg_batch,
            "seg_crop": cfg.seg_crop, "seg_class_maps": classes,
            "seg_seconds": round(time.perf_counter() - tick, 1),
            "seg_precision": BF16 if bf16 else FLOAT32}
    return Segmenter(net.to(memory_format=torch.contiguous_format).eval(), meta)
