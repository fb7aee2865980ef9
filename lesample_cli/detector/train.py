"""Training the crop classifier from the project's own renders, reproducibly from a seed.

Rendering is split into fixed chunks of scenes, rendered by worker processes (each scene has
its own seed, so the result does not depend on the number of workers); training runs on a
fixed number of torch threads with deterministic algorithms, so a seed gives the same weights.
Confidences are calibrated by one temperature fitted on the validation renders (Guo et al.,
2017, "On calibration of modern neural networks").

With ``not_an_item`` (``train-detector --no-item``) the classifier learns one more class than
the catalogue's, "no item": once the segmenter is trained, it looks at every training and
validation render (with depth and without, as
the detector will) and each instance it finds there whose pixels lie mostly on none of the
items (the robot's arm, a distractor, a patch of the table or the tote) becomes a crop of
that class: the hard negatives of a detector's background class, mined from its own
mistakes.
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
from lesample.detector import data, scenes, segnet
from lesample.detector.crops import crops
from lesample.detector.inputs import Capture
from lesample.detector.model import find_instances
from lesample.detector.net import (Classifier, CropNet, segmenter_from_record,
                                   segmenter_record, to_tensors)
from lesample.detector.train_seg import train_segmenter

CHUNK = 100  # scenes per rendering job
THREADS = 1  # a second thread mostly waits for a core on a shared machine
NO_ITEM_SHARE = 0.5  # a found instance is no item when more of its pixels are on none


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
    seg_scale: int = segnet.SCALE_OUT  # image pixels per pixel of the segmenter's maps
    # the segmenter also maps each pixel's class (``train-detector --class-maps``; off in the
    # shipped weights: it trains in about 24 minutes here against the 20 of the target)
    seg_class_maps: bool = False
    # the classifier's "no item" class, from what the trained segmenter finds in the
    # training and validation renders that is no item (``mine_no_items``; ``train-detector
    # --no-item``, off in the shipped weights: docs/perception-log.md, "No item")
    not_an_item: bool = False


def precision_note(shipped: dict, native: bool | None = None) -> str | None:
    """What to tell someone about to train here whose segmenter will train in another
    precision than the shipped weights' (``shipped``: their metadata; ``native``: whether
    this CPU has native bfloat16, ``segnet.native_bf16()`` by default), or None."""
    native = segnet.native_bf16() if native is None else native
    here = segnet.BF16 if native else segnet.FLOAT32
    there = segnet.trained_precision(shipped)
    if here == there:
        return None
    slower = "" if native else ", slower (the defaults: 19 to 27 minutes on 2 cores, not 17)"
    return (f"this CPU trains the segmenter in {here}{slower}; the shipped weights were "
            f"trained in {there}, so the same seed gives other weights: as good on held-out "
            "renders, but check them in the loop (bench/detector_scenes.py, physical Table I) "
            "before you use them (docs/perception.md, Training)")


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
           seg_scale: int = segnet.SCALE_OUT):
    """The crops of ``n_scenes`` scenes of ``split`` and the segmenter's set of the first
    ``seg_scenes`` of them (None when 0)."""
    jobs = [(split, s, min(CHUNK, n_scenes - s), seed, max(0, min(CHUNK, seg_scenes - s)),
             seg_scale)
            for s in range(0, n_scenes, CHUNK)]
    parts = _chunked(_render_chunk, jobs, workers)
    crops_set = _joined([p for p, _ in parts])
    segs = [s for _, s in parts if s is not None]
    return crops_set, (scenes.SegSet.concat(segs) if segs else None)


def _mine_chunk(job: tuple) -> data.Dataset:
    """``no_item_crops`` of scenes ``start .. start + count - 1`` of ``split``, by the
    segmenter ``record`` (as a weights file holds it)."""
    split, start, count, seed, record, meta, label = job
    torch.set_num_threads(1)  # one look runs on one thread, as the detector's do
    segmenter = segmenter_from_record(record, "the segmenter being trained", meta)
    segmenter.mirror = False  # one pass a look, not two: only its false finds are wanted
    return _dataset([c for scene in scenes.scenes(split, count, seed, start)
                     for c in no_item_crops(segmenter, scene, label)])


def no_item_crops(segmenter, scene: scenes.Rendered, label: int) -> list[tuple]:
    """The crops, labelled ``label``, of the instances ``segmenter`` finds in ``scene``, with
    depth and without, that lie mostly (``NO_ITEM_SHARE``) on none of the scene's items."""
    f = scene.frame
    shot = Capture(f.rgb, f.depth, f.K, f.T_world_cam, scene.box_slots)
    cut = []
    for use_depth in (True, False):
        found = find_instances(segmenter, shot, use_depth)
        for c in crops(found):
            mine = found.instances == found.names.index(c.name) + 1
            if np.mean(f.instances[mine] == 0) > NO_ITEM_SHARE:
                cut.append((c.patch, c.features, label, c.pixels))
    return cut


def mine_no_items(split: str, n_scenes: int, seed: int, workers: int, segmenter,
                  label: int) -> data.Dataset:
    """The "no item" crops of ``n_scenes`` renders of ``split`` (``_mine_chunk``)."""
    record = segmenter_record(segmenter.net)
    jobs = [(split, s, min(CHUNK, n_scenes - s), seed, record, segmenter.meta, label)
            for s in range(0, n_scenes, CHUNK)]
    return _joined(_chunked(_mine_chunk, jobs, workers))


def _chunked(job: Callable, jobs: list[tuple], workers: int) -> list:
    """``job`` of each of ``jobs``, in order, by ``workers`` processes (one: in this one)."""
    if workers <= 1:
        return [job(j) for j in jobs]
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        return pool.map(job, jobs)


def _joined(parts: list[data.Dataset]) -> data.Dataset:
    """One crop set of ``parts``, in order."""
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
    train_set, seg_set = render("train", cfg.train_scenes, cfg.seed, cfg.workers,
                                min(cfg.seg_scenes, cfg.train_scenes), cfg.seg_scale)
    val_set, _ = render("val", cfg.val_scenes, cfg.seed, cfg.workers)
    log(f"rendered {len(train_set.labels)} training and {len(val_set.labels)} validation crops, "
        f"{len(seg_set.height)} segmenter scenes, in {time.perf_counter() - tick:.0f} s")
    segmenter = train_segmenter(seg_set, cfg, log, len(classes) if cfg.seg_class_maps else 0)
    del seg_set
    no_item = {}
    if cfg.not_an_item:
        mined = time.perf_counter()
        label = len(classes)
        found = [mine_no_items(split, n, cfg.seed, cfg.workers, segmenter, label)
                 for split, n in (("train", cfg.train_scenes), ("val", cfg.val_scenes))]
        train_set, val_set = _joined([train_set, found[0]]), _joined([val_set, found[1]])
        no_item = {"no_item_crops": int(len(found[0].labels)),
                   "no_item_val_crops": int(len(found[1].labels)),
                   "no_item_seconds": round(time.perf_counter() - mined, 1)}
        log(f"found {len(found[0].labels)} instances of no item in the training renders and "
            f"{len(found[1].labels)} in the validation ones, in {no_item['no_item_seconds']:.0f} s")
    x, f = to_tensors(train_set.patches, train_set.features)
    y = torch.from_numpy(train_set.labels)
    torch.manual_seed(cfg.seed)  # the classifier's first weights, whatever the segmenter drew
    net = CropNet(len(classes) + cfg.not_an_item)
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
    items = labels < len(classes)
    accuracy = float((logits[items].argmax(1) == labels[items]).float().mean())
    if cfg.not_an_item:
        rejected = (logits[~items].argmax(1) == len(classes)).float().mean() if (~items).any() \
            else torch.tensor(float("nan"))
        no_item["no_item_val_rejected"] = round(float(rejected), 4)
    log(f"validation accuracy {accuracy:.4f}, temperature {temperature:.3f}"
        + (f", no item rejected {no_item['no_item_val_rejected']:.4f}" if cfg.not_an_item else ""))
    meta = {"seed": cfg.seed, "train_scenes": cfg.train_scenes, "val_scenes": cfg.val_scenes,
            "epochs": cfg.epochs, "train_crops": int(len(y)), "val_accuracy": round(accuracy, 4),
            "train_seconds": round(time.perf_counter() - tick, 1), "torch": str(torch.__version__),
            **segmenter.meta, **no_item}
    return Classifier(net, classes, temperature, meta, segmenter, not_an_item=cfg.not_an_item)
