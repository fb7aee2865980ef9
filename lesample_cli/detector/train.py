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
from lesample.detector import data, scenes, segment
from lesample.detector.crops import crops
from lesample.detector.net import Classifier, CropNet, to_tensors
from lesample.detector.train_seg import train_segmenter

CHUNK = 100  # scenes per rendering job
THREADS = 1  # a second thread mostly waits for a core on a shared machine


@dataclass(frozen=True)
class TrainConfig:
    seed: int = 0
    train_scenes: int = 1500
    val_scenes: int = 150
    epochs: int = 10
    batch: int = 128
    lr: float = 3e-3
    workers: int = 2
    seg_scenes: int = 1500  # the first of the training scenes also train the segmenter
    seg_steps: int = 12000
    seg_width: int = 16  # the segmenter's channels at its finest level
    seg_batch: int = 16
    seg_crop: int = 224  # the segmenter trains on square crops of the image, pixels
    seg_lr: float = 4e-3
    seg_scale: int = segment.SCALE_OUT  # image pixels per pixel of the segmenter's maps
    # the segmenter also maps each pixel's class (``train-detector --class-maps``; off in the
    # shipped weights: it trains in about 24 minutes here against the 20 of the target)
    seg_class_maps: bool = False


def precision_note(shipped: dict, native: bool | None = None) -> str | None:
    """What to tell someone about to train here whose segmenter will train in another
    precision than the shipped weights' (``shipped``: their metadata; ``native``: whether
    this CPU has native bfloat16, ``segment.native_bf16()`` by default), or None."""
    native = segment.native_bf16() if native is None else native
    here = segment.BF16 if native else segment.FLOAT32
    there = segment.trained_precision(shipped)
    if here == there:
        return None
    slower = "" if native else ", slower (the defaults: about 23 minutes on 2 cores, not 17)"
    return (f"this CPU trains the segmenter in {here}{slower}; the shipped weights were "
            f"trained in {there}, so the same seed gives other weights, as good on held-out "
            "renders (docs/perception.md, Training)")


def _render_chunk(job: tuple[str, int, int, int, int, int]):
    """Crops of every visible item, and the segmenter's samples of the first ``with_seg``
    scenes, from one rendering of scenes ``start .. start + count - 1``."""
    split, start, count, seed, with_seg, scale = job
    names = default_catalogue().names
    cut, seg = [], []
    for k, scene in enumerate(scenes.scenes(split, count, seed, start)):
        cut += [(c.patch, c.features, names.index(scene.classes[c.name]), c.pixels)
                for c in crops(scene.frame)]
        if k < with_seg:
            kinds = [names.index(scene.classes[n]) for n in scene.frame.names]
            seg.append(scenes.seg_sample(scene.frame, kinds, scale))
    return _dataset(cut), (scenes.seg_set(seg) if seg else None)


def _dataset(cut: list[tuple]) -> data.Dataset:
    if not cut:
        return data.Dataset.empty()
    patches, feats, labels, pixels = zip(*cut)
    return data.Dataset(np.stack(patches), np.stack(feats), np.array(labels, np.int64),
                        np.array(pixels, np.int64))


def render(split: str, n_scenes: int, seed: int, workers: int, seg_scenes: int = 0,
           seg_scale: int = segment.SCALE_OUT):
    """The crops of ``n_scenes`` scenes of ``split`` and the segmenter's set of the first
    ``seg_scenes`` of them (None when 0)."""
    jobs = [(split, s, min(CHUNK, n_scenes - s), seed, max(0, min(CHUNK, seg_scenes - s)),
             seg_scale)
            for s in range(0, n_scenes, CHUNK)]
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            parts = pool.map(_render_chunk, jobs)
    else:
        parts = [_render_chunk(j) for j in jobs]
    crops_set = data.Dataset(*(np.concatenate([getattr(p, f) for p, _ in parts])
                               for f in ("patches", "features", "labels", "pixels")))
    segs = [s for _, s in parts if s is not None]
    return crops_set, (scenes.SegSet.concat(segs) if segs else None)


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
    train_set, seg_set = render("train", cfg.train_scenes, cfg.seed, cfg.workers,
                                min(cfg.seg_scenes, cfg.train_scenes), cfg.seg_scale)
    val_set, _ = render("val", cfg.val_scenes, cfg.seed, cfg.workers)
    log(f"rendered {len(train_set.labels)} training and {len(val_set.labels)} validation crops, "
        f"{len(seg_set.height)} segmenter scenes, in {time.perf_counter() - tick:.0f} s")
    segmenter = train_segmenter(seg_set, cfg, log, len(classes) if cfg.seg_class_maps else 0)
    del seg_set
    x, f = to_tensors(train_set.patches, train_set.features)
    y = torch.from_numpy(train_set.labels)
    torch.manual_seed(cfg.seed)  # the classifier's first weights, whatever the segmenter drew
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
            "train_seconds": round(time.perf_counter() - tick, 1), "torch": str(torch.__version__),
            **segmenter.meta}
    return Classifier(net, classes, temperature, meta, segmenter)
