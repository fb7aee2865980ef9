"""Training the classifier on a user's labelled images (``train-detector --data``).

Each labelled box becomes one crop, cut as the detector will cut it: the instance the
segmenter finds in the image that best overlaps the box (box IoU >= 0.5) gives the mask;
failing that, the COCO polygon or the box itself. The size features come from depth as at
inference (the table plane's contact depth for an image without depth). The classifier starts
from the base weights (the shipped ones by default), keeps their segmenter and their "no
item" output (which the user's boxes, all items, never ask for), trains on 90 % of the images
and fits its temperature on the rest.
"""

from __future__ import annotations

import copy
import time
from typing import Callable

import numpy as np
import torch
from torch import nn

from lesample.detector.camera import Frame
from lesample.detector.crops import crop_instance
from lesample.detector.data import Dataset
from lesample.detector.datasets import Labelled, polygon_mask
from lesample.detector.inputs import load_capture
from lesample.detector.metrics import box_iou, match
from lesample.detector.model import ImageDetector
from lesample.detector.net import Classifier, to_tensors
from lesample.detector.train import augment, fit_temperature


def labelled_crops(detector: ImageDetector, items: list[Labelled], **inputs) -> Dataset:
    cut = []
    for item in items:
        shot = load_capture(item.image, **inputs)
        frame = detector.find(shot, use_depth=shot.depth is not None)
        masks = _masks(frame, item)
        labelled = np.zeros(frame.instances.shape, np.int32)
        for k, mask in enumerate(masks, 1):
            labelled[mask] = k
        truth = Frame(frame.rgb, frame.depth, labelled, tuple(str(k) for k in range(1, len(masks) + 1)),
                      frame.K, frame.T_world_cam)
        for k, label in enumerate(item.labels, 1):
            crop = crop_instance(truth, k)
            if crop is not None:
                cut.append((crop.patch, crop.features, label, crop.pixels))
    if not cut:
        return Dataset.empty()
    patches, feats, labels, pixels = zip(*cut)
    return Dataset(np.stack(patches), np.stack(feats), np.array(labels, np.int64),
                   np.array(pixels, np.int64))


def _masks(frame: Frame, item: Labelled) -> list[np.ndarray]:
    n = len(frame.names)
    found = [frame.instances == k for k in range(1, n + 1)]
    boxes = np.array([_bbox(m) for m in found]).reshape(-1, 4)
    best = dict((t, f) for f, t in match(box_iou(boxes, item.boxes)))
    out = []
    for t, box in enumerate(item.boxes):
        if t in best:
            out.append(found[best[t]])
        elif item.polygons and item.polygons[t]:
            out.append(polygon_mask(item.polygons[t], frame.instances.shape))
        else:
            mask = np.zeros(frame.instances.shape, bool)
            x0, y0, x1, y1 = (int(round(v)) for v in box)
            mask[max(y0, 0):y1, max(x0, 0):x1] = True
            out.append(mask)
    return out


def _bbox(mask: np.ndarray) -> tuple[float, float, float, float]:
    v, u = np.nonzero(mask)
    return float(u.min()), float(v.min()), float(u.max() + 1), float(v.max() + 1)


def finetune(base: ImageDetector, items: list[Labelled], seed: int = 0, epochs: int = 10,
             lr: float = 1e-3, batch: int = 64, log: Callable[[str], None] = print,
             **inputs) -> Classifier:
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(items))
    n_val = max(1, len(items) // 10) if len(items) >= 5 else 0
    val_items = [items[k] for k in order[:n_val]]
    train_items = [items[k] for k in order[n_val:]]
    tick = time.perf_counter()
    train_set = labelled_crops(base, train_items, **inputs)
    val_set = labelled_crops(base, val_items, **inputs) if val_items else train_set
    log(f"{len(train_set.labels)} training crops from {len(train_items)} images, "
        f"{len(val_set.labels)} for the temperature")
    net = copy.deepcopy(base.classifier.net)
    x, f = to_tensors(train_set.patches, train_set.features)
    y = torch.from_numpy(train_set.labels)
    opt = torch.optim.AdamW(net.parameters(), lr=lr, weight_decay=1e-4)
    gen = torch.Generator().manual_seed(seed)
    for epoch in range(epochs):
        net.train()
        perm = torch.randperm(len(y), generator=gen)
        total = 0.0
        for start in range(0, len(y), batch):
            idx = perm[start:start + batch]
            xb, fb = augment(x[idx].clone(), f[idx], gen)
            loss = nn.functional.cross_entropy(net(xb, fb), y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        log(f"epoch {epoch + 1}/{epochs}: loss {total / max(len(y), 1):.4f}")
    net.eval()
    with torch.no_grad():
        logits = net(*to_tensors(val_set.patches, val_set.features))
    temperature = fit_temperature(logits, torch.from_numpy(val_set.labels))
    meta = {**base.classifier.meta, "finetuned_on": len(items), "finetune_crops": int(len(y)),
            "finetune_epochs": epochs, "finetune_seed": seed,
            "finetune_seconds": round(time.perf_counter() - tick, 1)}
    return Classifier(net, base.classifier.classes, temperature, meta, base.segmenter,
                      not_an_item=base.classifier.not_an_item)
