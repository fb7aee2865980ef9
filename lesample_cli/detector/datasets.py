"""A user's labelled images in the common formats, mapped onto the catalogue's classes.

* **Pascal VOC**: ``DIR/Annotations/*.xml`` (one file per image: ``filename``, and per
  ``object`` its ``name`` and ``bndbox`` xmin, ymin, xmax, ymax in pixels); the image in
  ``DIR/JPEGImages/``, ``DIR/images/`` or ``DIR/`` by its ``filename``.
* **COCO**: a JSON file (``--data FILE.json``, or ``DIR/annotations.json``, or the one
  ``.json`` in ``DIR/annotations/``) with ``images`` (``id``, ``file_name``), ``categories``
  (``id``, ``name``) and ``annotations`` (``image_id``, ``category_id``, ``bbox`` x, y, w, h;
  ``segmentation`` polygons are used for masks when present; ``iscrowd`` ones are skipped);
  images in ``DIR/images/`` or ``DIR/`` by their ``file_name``.
* **Class map** (``--classes FILE``, YAML or JSON): ``data set name: catalogue class``, or
  ``null`` to ignore that label. A label that is already a catalogue class maps to itself.

Every problem is a FormatError naming the file.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lesample.errors import FileError, FormatError

IMAGE_DIRS = ("JPEGImages", "images", ".")


@dataclass
class Labelled:
    image: str
    boxes: np.ndarray  # (N, 4) float: x0, y0, x1, y1, pixels
    labels: tuple[int, ...]  # catalogue class index of each box
    polygons: tuple = ()  # per box: a list of [x0, y0, x1, y1, ...] polygons, or None


def load_class_map(path: str | None) -> dict[str, str | None]:
    if path is None:
        return {}
    import yaml

    if not Path(path).is_file():
        raise FileError("no such class-map file", source=path)
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise FormatError(f"not a YAML/JSON class map ({type(err).__name__})", source=path) from None
    if not isinstance(data, dict) or not all(v is None or isinstance(v, str) for v in data.values()):
        raise FormatError("a class map is a mapping 'label: catalogue class' (or null)",
                          source=path)
    return {str(k): v for k, v in data.items()}


class _Mapper:
    def __init__(self, classes: tuple[str, ...], mapping: dict[str, str | None], source: str):
        bad = sorted(v for v in mapping.values() if v is not None and v not in classes)
        if bad:
            raise FormatError(f"class map names {bad}, not catalogue classes {list(classes)}")
        self.classes, self.mapping, self.source = classes, mapping, source
        self.unknown: set[str] = set()

    def __call__(self, label: str) -> int | None:
        target = self.mapping.get(label, label if label in self.classes else "?")
        if target == "?":
            self.unknown.add(label)
            return None
        return None if target is None else self.classes.index(target)

    def check(self) -> None:
        if self.unknown:
            raise FormatError(f"labels {sorted(self.unknown)} are not catalogue classes: map them "
                              "with --classes FILE (or to null to ignore them)", source=self.source)


def load_data(path: str, classes: tuple[str, ...], class_map: str | None = None) -> list[Labelled]:
    """The labelled images of a VOC folder or a COCO file or folder."""
    mapper = _Mapper(classes, load_class_map(class_map), path)
    p = Path(path)
    if not p.exists():
        raise FileError("no such data set", source=path)
    if p.is_dir() and (p / "Annotations").is_dir():
        items = _voc(p, mapper)
    else:
        items = _coco(_coco_file(p), mapper)
    mapper.check()
    if not items:
        raise FormatError("the data set holds no labelled image", source=path)
    return items


def _find_image(root: Path, name: str, source: str) -> str:
    for sub in IMAGE_DIRS:
        candidate = root / sub / name
        if candidate.is_file():
            return str(candidate)
    raise FileError(f"image {name!r} not found under {', '.join(IMAGE_DIRS)}", source=source)


def _voc(root: Path, mapper: _Mapper) -> list[Labelled]:
    out = []
    for xml in sorted((root / "Annotations").glob("*.xml")):
        try:
            tree = ET.parse(xml).getroot()
            name = tree.findtext("filename")
            boxes, labels = [], []
            for obj in tree.iter("object"):
                label = mapper((obj.findtext("name") or "").strip())
                box = obj.find("bndbox")
                if label is None:
                    continue
                boxes.append([float(box.findtext(k)) for k in ("xmin", "ymin", "xmax", "ymax")])
                labels.append(label)
        except (ET.ParseError, AttributeError, TypeError, ValueError) as err:
            raise FormatError(f"not a Pascal VOC annotation ({type(err).__name__})",
                              source=str(xml)) from None
        if not name:
            raise FormatError("VOC annotation without <filename>", source=str(xml))
        out.append(Labelled(_find_image(root, name, str(xml)),
                            np.array(boxes, float).reshape(-1, 4), tuple(labels)))
    return out


def _coco_file(p: Path) -> Path:
    if p.is_file():
        return p
    for candidate in [p / "annotations.json", *sorted((p / "annotations").glob("*.json"))]:
        if candidate.is_file():
            return candidate
    raise FileError("neither a VOC folder (Annotations/) nor a COCO JSON file", source=str(p))


def _coco(path: Path, mapper: _Mapper) -> list[Labelled]:
    try:
        data = json.loads(path.read_text())
        categories = {int(c["id"]): str(c["name"]) for c in data["categories"]}
        images = {int(i["id"]): str(i["file_name"]) for i in data["images"]}
        per_image: dict[int, list] = {k: [] for k in images}
        for a in data["annotations"]:
            if a.get("iscrowd"):
                continue
            label = mapper(categories[int(a["category_id"])])
            if label is None:
                continue
            x, y, w, h = (float(v) for v in a["bbox"])
            seg = a.get("segmentation")
            per_image[int(a["image_id"])].append(([x, y, x + w, y + h], label,
                                                  seg if isinstance(seg, list) else None))
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as err:
        raise FormatError(f"not a COCO annotation file ({type(err).__name__}: {err})"[:200],
                          source=str(path)) from None
    root = path.parent.parent if path.parent.name == "annotations" else path.parent
    out = []
    for k, name in sorted(images.items()):
        anns = per_image[k]
        out.append(Labelled(_find_image(root, name, str(path)),
                            np.array([a[0] for a in anns], float).reshape(-1, 4),
                            tuple(a[1] for a in anns), tuple(a[2] for a in anns)))
    return out


def polygon_mask(polygons, shape: tuple[int, int]) -> np.ndarray:
    from PIL import Image, ImageDraw

    img = Image.new("L", (shape[1], shape[0]), 0)
    draw = ImageDraw.Draw(img)
    for poly in polygons:
        if len(poly) >= 6:
            draw.polygon([float(v) for v in poly], fill=1)
    return np.asarray(img, bool)


# --- writing our renders in these formats (tests, and a user's template) ------------------

def _boxes_of(instances: np.ndarray, keep: list[int]) -> list[list[float]]:
    out = []
    for k in keep:
        v, u = np.nonzero(instances == k)
        out.append([float(u.min()), float(v.min()), float(u.max() + 1), float(v.max() + 1)])
    return out


def write_voc(folder: Path, renders, classes: tuple[str, ...], min_pixels: int = 46) -> None:
    """Each render's PNG in ``JPEGImages/`` and its visible items' boxes in ``Annotations/``."""
    from PIL import Image

    (folder / "JPEGImages").mkdir(parents=True, exist_ok=True)
    (folder / "Annotations").mkdir(parents=True, exist_ok=True)
    for n, scene in enumerate(renders):
        f = scene.frame
        name = f"scene{n:04d}.png"
        Image.fromarray(f.rgb).save(folder / "JPEGImages" / name)
        counts = np.bincount(f.instances.ravel(), minlength=len(f.names) + 1)
        keep = [k for k in range(1, len(f.names) + 1) if counts[k] >= min_pixels]
        objects = "".join(
            f"<object><name>{scene.classes[f.names[k - 1]]}</name><difficult>0</difficult>"
            f"<bndbox><xmin>{b[0]:.0f}</xmin><ymin>{b[1]:.0f}</ymin><xmax>{b[2]:.0f}</xmax>"
            f"<ymax>{b[3]:.0f}</ymax></bndbox></object>"
            for k, b in zip(keep, _boxes_of(f.instances, keep)))
        h, w = f.rgb.shape[:2]
        (folder / "Annotations" / f"scene{n:04d}.xml").write_text(
            f"<annotation><filename>{name}</filename><size><width>{w}</width><height>{h}"
            f"</height><depth>3</depth></size>{objects}</annotation>\n")


def write_coco(path: Path, renders, classes: tuple[str, ...], min_pixels: int = 46) -> None:
    """Each render's PNG in ``images/`` next to ``path``, and one COCO JSON of boxes."""
    from PIL import Image

    (path.parent / "images").mkdir(parents=True, exist_ok=True)
    images, annotations = [], []
    for n, scene in enumerate(renders):
        f = scene.frame
        name = f"scene{n:04d}.png"
        Image.fromarray(f.rgb).save(path.parent / "images" / name)
        h, w = f.rgb.shape[:2]
        images.append({"id": n + 1, "file_name": name, "width": w, "height": h})
        counts = np.bincount(f.instances.ravel(), minlength=len(f.names) + 1)
        keep = [k for k in range(1, len(f.names) + 1) if counts[k] >= min_pixels]
        for k, (x0, y0, x1, y1) in zip(keep, _boxes_of(f.instances, keep)):
            annotations.append({"id": len(annotations) + 1, "image_id": n + 1,
                                "category_id": classes.index(scene.classes[f.names[k - 1]]) + 1,
                                "bbox": [x0, y0, x1 - x0, y1 - y0], "area": int(counts[k]),
                                "iscrowd": 0})
    categories = [{"id": k + 1, "name": c} for k, c in enumerate(classes)]
    path.write_text(json.dumps({"images": images, "annotations": annotations,
                                "categories": categories}, indent=1))
