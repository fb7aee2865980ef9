"""Scores of a detector against labels: matching found instances to true ones (mask or box
IoU), detection precision and recall per class, the confusion of the matched, and calibration
(expected calibration error, ECE, of the top-1 confidence over equal-width bins; Guo et al.,
2017) with its reliability diagram. Pure numpy (matplotlib only to draw).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

BINS = 15
IOU = 0.5
SIZE_BINS = (0, 200, 500, 1000, 3000)  # visible pixels of a true instance: recall per bin


def ece(confidence: np.ndarray, correct: np.ndarray, bins: int = BINS) -> float:
    """sum_b |B_b| / n * |acc(B_b) - conf(B_b)| over equal-width confidence bins."""
    edges = np.linspace(0.0, 1.0, bins + 1)
    total = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (confidence > lo) & (confidence <= hi)
        if inside.any():
            total += inside.mean() * abs(correct[inside].mean() - confidence[inside].mean())
    return float(total)


def reliability(confidence: np.ndarray, correct: np.ndarray, bins: int = BINS) -> list[dict]:
    edges = np.linspace(0.0, 1.0, bins + 1)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (confidence > lo) & (confidence <= hi)
        if inside.any():
            out.append({"lo": round(float(lo), 4), "hi": round(float(hi), 4), "n": int(inside.sum()),
                        "confidence": round(float(confidence[inside].mean()), 4),
                        "accuracy": round(float(correct[inside].mean()), 4)})
    return out


def match(iou: np.ndarray, threshold: float = IOU) -> list[tuple[int, int]]:
    """Greedy one-to-one matching of (found, true) pairs by IoU, best first, IoU >= threshold."""
    pairs = []
    if iou.size == 0:
        return pairs
    used_f, used_t = set(), set()
    for flat in np.argsort(-iou, axis=None, kind="stable"):
        f, t = np.unravel_index(flat, iou.shape)
        if iou[f, t] < threshold:
            break
        if f not in used_f and t not in used_t:
            pairs.append((int(f), int(t)))
            used_f.add(f)
            used_t.add(t)
    return pairs


def mask_iou(found: np.ndarray, true: np.ndarray, n_found: int, n_true: int) -> np.ndarray:
    """(n_found, n_true) IoU of the instance maps' labels 1..n."""
    joint = np.bincount(found.ravel() * (n_true + 1) + true.ravel(),
                        minlength=(n_found + 1) * (n_true + 1)).reshape(n_found + 1, n_true + 1)
    inter = joint[1:, 1:].astype(float)
    area_f, area_t = joint[1:].sum(axis=1), joint[:, 1:].sum(axis=0)
    return inter / np.maximum(area_f[:, None] + area_t[None, :] - inter, 1)


def box_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) IoU of boxes x0, y0, x1, y1."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    lo = np.maximum(a[:, None, :2], b[None, :, :2])
    hi = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.prod(np.clip(hi - lo, 0, None), axis=2)
    area = lambda x: np.prod(x[:, 2:] - x[:, :2], axis=1)  # noqa: E731
    return inter / np.maximum(area(a)[:, None] + area(b)[None, :] - inter, 1e-9)


@dataclass
class Tally:
    """Everything counted over a set of images."""

    classes: tuple[str, ...]
    true_class: list[int] = field(default_factory=list)  # of each matched pair
    probs: list[np.ndarray] = field(default_factory=list)  # of each matched pair
    missed: list[int] = field(default_factory=list)  # class of each unmatched true instance
    spurious: list[int] = field(default_factory=list)  # top-1 class of each unmatched found one
    supports_right: int = 0
    supports_total: int = 0
    # of the supports checked, those whose true support is an item seen but not found: no
    # geometry can name it, so these are the detector's misses, not the geometry's
    supports_unfound: int = 0
    images: int = 0
    sizes: list[tuple[int, bool]] = field(default_factory=list)  # (visible pixels, found)
    under: list[tuple[bool, bool]] = field(default_factory=list)  # (another item on it, found)

    def add(self, probs: np.ndarray, true: list[int], pairs: list[tuple[int, int]],
            sizes: list[int] | None = None, under: list[bool] | None = None) -> None:
        """One image: the found instances' confidences, the true instances' classes, the
        matched (found, true) pairs, and when known the true instances' visible pixels and
        whether another item rests on each."""
        self.images += 1
        matched_f = {f for f, _ in pairs}
        matched_t = {t for _, t in pairs}
        if sizes is not None:
            self.sizes += [(int(a), t in matched_t) for t, a in enumerate(sizes)]
        if under is not None:
            self.under += [(bool(u), t in matched_t) for t, u in enumerate(under)]
        for f, t in pairs:
            self.true_class.append(true[t])
            self.probs.append(probs[f])
        self.missed += [c for t, c in enumerate(true) if t not in matched_t]
        self.spurious += [int(np.argmax(probs[f])) for f in range(len(probs)) if f not in matched_f]

    def summary(self) -> dict:
        n = len(self.classes)
        y = np.array(self.true_class, int)
        p = np.array(self.probs).reshape(-1, n)
        pred = p.argmax(axis=1) if len(p) else np.zeros(0, int)
        correct = pred == y
        conf = p.max(axis=1) if len(p) else np.zeros(0)
        tp, fn, fp = len(y), len(self.missed), len(self.spurious)
        matrix = np.zeros((n + 1, n + 1), int)  # last row: spurious; last column: missed
        np.add.at(matrix, (y, pred), 1)
        np.add.at(matrix, (np.array(self.missed, int), n), 1)
        np.add.at(matrix, (n, np.array(self.spurious, int)), 1)
        per_class = {}
        for k, name in enumerate(self.classes):
            hit = int(matrix[k, k])
            true_k, found_k = int(matrix[k].sum()), int(matrix[:, k].sum())
            per_class[name] = {"true": true_k, "found": found_k,
                               "precision": _ratio(hit, found_k), "recall": _ratio(hit, true_k)}
        precision, recall = _ratio(tp, tp + fp), _ratio(tp, tp + fn)
        return {
            "images": self.images, "true_instances": tp + fn, "found_instances": tp + fp,
            "matched": tp, "detection_precision": precision, "detection_recall": recall,
            "detection_f1": _ratio(2 * tp, 2 * tp + fp + fn),
            "top1_accuracy": round(float(correct.mean()), 4) if len(y) else None,
            "ece_top1": round(ece(conf, correct), 4) if len(y) else None,
            "supports_right": _ratio(self.supports_right, self.supports_total),
            "supports_checked": self.supports_total,
            "supports_right_when_support_found": _ratio(
                self.supports_right, self.supports_total - self.supports_unfound),
            "supports_with_support_unfound": self.supports_unfound,
            "per_class": per_class, "confusion": matrix.tolist(),
            "confusion_axes": list(self.classes) + ["(none)"],
            "reliability": reliability(conf, correct) if len(y) else [],
            "recall_by_visible_pixels": self.recall_by_size(),
            "recall_by_stacking": self.recall_by_stacking(),
            "detection_lower_items_apart": self.lower_items_apart()}

    def recall_by_size(self) -> list[dict]:
        """Detection recall of the true instances by how many of their pixels are seen."""
        if not self.sizes:
            return []
        area = np.array([a for a, _ in self.sizes])
        found = np.array([f for _, f in self.sizes])
        which = np.digitize(area, SIZE_BINS[1:])
        out = []
        for b, lo in enumerate(SIZE_BINS):
            inside = which == b
            hi = SIZE_BINS[b + 1] if b + 1 < len(SIZE_BINS) else None
            out.append({"pixels_from": lo, "pixels_below": hi, "true": int(inside.sum()),
                        "recall": _ratio(int(found[inside].sum()), int(inside.sum()))})
        return out

    def recall_by_stacking(self) -> dict:
        """Detection recall of the true instances with another item resting on them (the
        lower items of stacks, seen as a strip below the one on top) and of the rest."""
        out = {}
        for key, on in (("under_another_item", True), ("rest", False)):
            hits = [f for u, f in self.under if u == on]
            if hits:
                out[key] = {"true": len(hits), "recall": _ratio(sum(hits), len(hits))}
        return out

    def lower_items_apart(self) -> dict:
        """Detection scored without the items that have another item on them: they are not
        true instances to find, and a find matched to one is neither right nor wrong (as a
        detection in one of COCO's ignored regions). Every other unmatched find still counts
        against precision, a piece of such an item that matched nothing included. Empty
        where the images did not say which items are under another."""
        if not self.under or len(self.under) != len(self.true_class) + len(self.missed):
            return {}
        tp = sum(f for u, f in self.under if not u)
        fn = sum(not f for u, f in self.under if not u)
        fp = len(self.spurious)
        return {"true": tp + fn, "found": tp + fp, "precision": _ratio(tp, tp + fp),
                "recall": _ratio(tp, tp + fn), "f1": _ratio(2 * tp, 2 * tp + fp + fn)}


def _ratio(a: int, b: int) -> float | None:
    return round(a / b, 4) if b else None


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _png(fig) -> bytes:
    """The figure as PNG bytes (closed): the caller writes its files together."""
    import io

    blob = io.BytesIO()
    fig.savefig(blob, dpi=100, format="png")
    _pyplot().close(fig)
    return blob.getvalue()


def draw_reliability(summary: dict, title: str = "") -> bytes:
    """The reliability diagram of the top-1 confidence, as PNG bytes."""
    plt = _pyplot()
    bins = summary["reliability"]
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot([0, 1], [0, 1], "--", color="grey", label="perfect calibration")
    if bins:
        width = bins[0]["hi"] - bins[0]["lo"]
        ax.bar([b["lo"] for b in bins], [b["accuracy"] for b in bins], width=width, align="edge",
               edgecolor="black", alpha=0.7, label="accuracy of the bin")
        ax.plot([b["confidence"] for b in bins], [b["accuracy"] for b in bins], "o", color="C3",
                label="mean confidence")
    ax.set_xlabel("top-1 confidence")
    ax.set_ylabel("accuracy")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_title(f"{title} ECE {summary['ece_top1']}")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return _png(fig)


def draw_confusion(summary: dict) -> bytes:
    """The confusion matrix as PNG bytes. Rows: true class (last: spurious finds), columns:
    predicted (last: missed)."""
    plt = _pyplot()
    m = np.array(summary["confusion"])
    names = summary["confusion_axes"]
    share = m / np.maximum(m.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.imshow(share, cmap="Blues", vmin=0, vmax=1)
    for i in range(len(names)):
        for j in range(len(names)):
            ax.text(j, i, str(m[i, j]), ha="center", va="center", fontsize=7,
                    color="white" if share[i, j] > 0.5 else "black")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=7)
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.set_xlabel("predicted (last: missed)")
    ax.set_ylabel("true (last: spurious find)")
    fig.tight_layout()
    return _png(fig)
