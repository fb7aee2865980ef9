"""The classifier: a small CNN over a 4-channel crop (RGB and the instance mask) joined with
three metric size features, giving logits over the catalogue's classes and, in weights
trained since 2026-12-18, one more: "no item" (the background class of a detector such as
Faster R-CNN), for what the segmenter finds that is none of the groceries. A temperature
fitted on held-out renders turns them into calibrated confidences.

The weights file (``torch.save`` of a plain dict, read with ``weights_only=True``) holds the
state dict, the class names it was trained on, the crop size, the temperature and how it was
trained.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from lesample.detector.crops import CROP, N_FEATURES
from lesample.errors import FormatError
from lesample.fileio import check_header, require_file

SHIPPED_WEIGHTS = Path(__file__).with_name("weights.pt")
FORMAT = "lesample-detector"
VERSION = 1
FEATURE_SCALE = 10.0  # metres -> the order of one
SMALL_BATCH = 32  # crops: up to this many run on one thread


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout),
                         nn.ReLU(inplace=True))


class CropNet(nn.Module):
    def __init__(self, n_classes: int, width: int = 16):
        super().__init__()
        w = width
        self.conv = nn.Sequential(_block(4, w), nn.MaxPool2d(2), _block(w, 2 * w), nn.MaxPool2d(2),
                                  _block(2 * w, 4 * w), nn.MaxPool2d(2), _block(4 * w, 4 * w),
                                  nn.AdaptiveAvgPool2d(1), nn.Flatten())
        self.head = nn.Sequential(nn.Linear(4 * w + N_FEATURES, 64), nn.ReLU(inplace=True),
                                  nn.Dropout(0.2), nn.Linear(64, n_classes))

    def forward(self, patches: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
        return self.head(torch.cat([self.conv(patches), features * FEATURE_SCALE], dim=1))


def to_tensors(patches: np.ndarray, features: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """uint8 (N, CROP, CROP, 4) crops to float (N, 4, CROP, CROP) in [-1, 1], and features."""
    x = torch.from_numpy(np.ascontiguousarray(patches)).permute(0, 3, 1, 2).float() / 127.5 - 1.0
    return x, torch.from_numpy(np.asarray(features, dtype=np.float32))


class Classifier:
    """A trained CropNet with its temperature, in eval mode."""

    def __init__(self, net: CropNet, classes: tuple[str, ...], temperature: float = 1.0,
                 meta: dict[str, Any] | None = None, segmenter: Any = None,
                 digest: str | None = None, not_an_item: bool = False):
        self.net, self.classes, self.temperature = net.eval(), classes, temperature
        self.not_an_item = not_an_item  # the net's last output is "no item"
        self.meta = meta or {}
        self.segmenter = segmenter  # the instance segmenter trained with it (segment.Segmenter)
        self.digest = digest  # of the weights file it was read from (``weights_digest``)

    @torch.no_grad()
    def scores(self, patches: np.ndarray, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Confidence vectors over the classes of a batch of crops, given that each is an
        item, and each crop's probability of being no item at all (zeros for weights without
        that output). A scene's few crops run fastest on one thread (no hand-over between
        threads); a large batch uses the process's threads."""
        if len(patches) == 0:
            return np.zeros((0, len(self.classes))), np.zeros(0)
        threads = torch.get_num_threads()
        if len(patches) <= SMALL_BATCH:
            torch.set_num_threads(1)
        try:
            logits = self.net(*to_tensors(patches, features)).double() / self.temperature
        finally:
            torch.set_num_threads(threads)
        n = len(self.classes)
        items = torch.softmax(logits[:, :n], dim=1).numpy()  # = the full softmax renormalised
        if not self.not_an_item:
            return items, np.zeros(len(items))
        return items, torch.softmax(logits, dim=1)[:, n].numpy()

    def probabilities(self, patches: np.ndarray, features: np.ndarray) -> np.ndarray:
        """``scores``' confidence vectors."""
        return self.scores(patches, features)[0]

    def save_checked(self, path: str | Path) -> None:
        """``save`` through lesample's one writer: atomic, a FileError naming the file."""
        import io

        from lesample.fileio import write_bytes

        blob = io.BytesIO()
        self.save(blob)
        write_bytes(path, blob.getvalue())

    def save(self, path) -> None:
        """To a path or a binary file object."""
        data = {"format": FORMAT, "version": VERSION, "classes": list(self.classes),
                "crop": CROP, "temperature": float(self.temperature),
                "not_an_item": self.not_an_item, "state_dict": self.net.state_dict(),
                "meta": self.meta}
        if self.segmenter is not None:
            data["segmenter"] = segmenter_record(self.segmenter.net)
        torch.save(data, path if hasattr(path, "write") else str(path))


def segmenter_record(net) -> dict:
    """A SegNet as the weights file holds it (``segmenter_from_record`` reads it back)."""
    from lesample.detector.segnet import INPUT

    return {"state_dict": net.state_dict(), "width": net.width, "input": INPUT,
            "outputs": net.outputs, "scale": net.scale, "inputs": net.inputs}


def weights_digest(path: str | Path | None = None) -> str:
    """The first 16 hex digits of the SHA-256 of a weights file (the shipped one when
    ``path`` is None): which weights a run perceived with, in its record."""
    source = str(path or SHIPPED_WEIGHTS)
    require_file(source, "weights file")
    return _digest(Path(source).read_bytes())


def _digest(raw: bytes) -> str:
    import hashlib

    return hashlib.sha256(raw).hexdigest()[:16]


def load_classifier(path: str | Path | None = None,
                    classes: tuple[str, ...] | None = None) -> Classifier:
    """Read a weights file (the shipped one when ``path`` is None); FileError / FormatError
    name the file when it is missing, not a weights file, or does not fit the catalogue."""
    import io

    source = str(path or SHIPPED_WEIGHTS)
    require_file(source, "weights file")
    raw = Path(source).read_bytes()  # once: loaded, and its digest
    try:
        data = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many kinds for a corrupt file
        raise FormatError(f"not a torch weights file ({type(err).__name__})", source=source) from None
    check_header(data, FORMAT, VERSION, source, "lesample detector weights file")
    names = tuple(data.get("classes") or ())
    if classes is not None and names != tuple(classes):
        raise FormatError(f"weights are for classes {list(names)}, the catalogue has "
                          f"{list(classes)}", source=source)
    if data.get("crop") != CROP:
        raise FormatError(f"weights are for {data.get('crop')}-pixel crops, not {CROP}", source=source)
    not_an_item = bool(data.get("not_an_item", False))
    net = CropNet(len(names) + not_an_item)
    try:
        net.load_state_dict(data["state_dict"])
    except (RuntimeError, KeyError, TypeError) as err:
        first = str(err).strip().splitlines()[0][:160]
        raise FormatError(f"weights do not fit the network: {first}", source=source) from None
    meta = dict(data.get("meta") or {})
    return Classifier(net, names, float(data.get("temperature", 1.0)), meta,
                      segmenter_from_record(data.get("segmenter"), source, meta), _digest(raw),
                      not_an_item)


def segmenter_from_record(data: Any, source: str, meta: dict):
    """The segmenter stored beside the classifier (``meta``: how the weights were trained),
    or None (weights of an older version)."""
    from lesample.detector.segment import Segmenter
    from lesample.detector.segnet import INPUT, SegNet

    if data is None:
        return None
    trained_on = data.get("input", "half") if isinstance(data, dict) else INPUT
    if trained_on != INPUT:
        seen = "half-resolution images" if trained_on == "half" else repr(trained_on)
        raise FormatError(f"the segmenter was trained on {seen}, this lesample feeds it "
                          "full-resolution ones (retrain: lesample train-detector)",
                          source=source)
    try:
        # older weights: 2 outputs (no votes), output scale 4, 5 input channels (no steps)
        net = SegNet(int(data["width"]), int(data.get("outputs", 2)), int(data.get("scale", 4)),
                     int(data.get("inputs", 5)))
        net.load_state_dict(data["state_dict"])
    except (RuntimeError, KeyError, TypeError, ValueError) as err:
        first = str(err).strip().splitlines()[0][:160]
        raise FormatError(f"segmenter weights do not fit the network: {first}",
                          source=source) from None
    return Segmenter(net, meta)
