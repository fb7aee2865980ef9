"""What a camera gives, read from files: the RGB image, depth if there is any, intrinsics and
pose; the robot's head camera supplies whatever is not given.

* **RGB**: any image PIL reads (PNG expected).
* **Depth** (``--depth``): a 16-bit PNG or a ``.npy`` array of the image's size, depth along
  the optical axis; units ``mm`` (the default for PNG) or ``m`` (the default for ``.npy``);
  0, negative or non-finite values mean no reading.
* **Camera** (``--camera``): a YAML or JSON file with ``fx``, ``fy``, ``cx``, ``cy`` (pixels)
  or ``K`` (3x3), and optionally the pose as ``T_world_cam`` (4x4, camera axes as OpenCV,
  world z up) or ``eye`` and ``target`` (world metres). Options (``--intrinsics
  fx,fy,cx,cy``) override the file. Defaults: the head camera's intrinsics, scaled to the
  image's size, and its pose (``sim/layout.py``).
* **Our captures**: a PNG with its ``.npz`` sidecar (``frame.py``) gives all of these, and its
  instance masks name what is found (the item ids); the masks are never used to find it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lesample.detector import camera
from lesample.detector.camera import Frame
from lesample.detector.frame import load_frame, load_rgb, sidecar_path
from lesample.errors import FormatError
from lesample.fileio import require_file

DEPTH_UNITS = {"mm": 1e-3, "m": 1.0}
DEFAULT_BOX_SLOTS = 4


@dataclass
class Capture:
    rgb: np.ndarray
    depth: np.ndarray | None  # metres, NaN where there is no reading; None: RGB only
    K: np.ndarray
    T_world_cam: np.ndarray
    box_slots: int
    reference: Frame | None = None  # a sidecar's masks: they name the found instances
    sources: dict | None = None


def load_capture(image: str, depth: str | None = None, depth_units: str | None = None,
                 camera_file: str | None = None, intrinsics: str | None = None,
                 box_slots: int | None = None) -> Capture:
    """The capture of ``image``: its sidecar when it has one and nothing else is given, else
    the image with the depth and camera files and options given."""
    given = depth or camera_file or intrinsics
    if not given and sidecar_path(image).is_file():
        frame, slots = load_frame(image)
        return Capture(frame.rgb, frame.depth, frame.K, frame.T_world_cam, box_slots or slots,
                       frame, {"sidecar": sidecar_path(image).name})
    rgb = load_rgb(image)
    h, w = rgb.shape[:2]
    K, pose = load_camera(camera_file, (w, h))
    if intrinsics:
        K = parse_intrinsics(intrinsics)
    metres = load_depth(depth, (h, w), depth_units) if depth else None
    sources = {"depth": Path(depth).name if depth else None,
               "camera": Path(camera_file).name if camera_file else ("options" if intrinsics
                                                                     else "head camera")}
    return Capture(rgb, metres, K, pose, box_slots or DEFAULT_BOX_SLOTS, None, sources)


def parse_intrinsics(text: str) -> np.ndarray:
    try:
        fx, fy, cx, cy = (float(v) for v in text.split(","))
    except ValueError:
        raise FormatError(f"--intrinsics wants fx,fy,cx,cy in pixels, not {text!r}") from None
    if fx <= 0 or fy <= 0:
        raise FormatError(f"--intrinsics: focal lengths must be positive, not {text!r}")
    return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=float)


def load_depth(path: str, shape: tuple[int, int], units: str | None = None) -> np.ndarray:
    """Metres, (H, W) float32, NaN where there is no reading."""
    require_file(path, "depth file")
    suffix = Path(path).suffix.lower()
    if suffix == ".npy":
        raw = _read_npy(path)
    elif suffix == ".png":
        raw = _read_png16(path)
    else:
        raise FormatError("depth must be a 16-bit .png or a .npy file", source=path)
    if raw.shape != shape:
        raise FormatError(f"depth is {raw.shape[1]}x{raw.shape[0]}, the image "
                          f"{shape[1]}x{shape[0]}", source=path)
    units = units or ("mm" if suffix == ".png" else "m")
    metres = raw.astype(np.float64) * DEPTH_UNITS[units]
    metres[~np.isfinite(metres) | (metres <= 0)] = np.nan
    if np.all(np.isnan(metres)):
        raise FormatError("depth holds no valid reading", source=path)
    if np.nanmedian(metres) > 50:
        raise FormatError(f"median depth {np.nanmedian(metres):.0f} m: are the units right "
                          f"(--depth-units, now {units})?", source=path)
    return metres.astype(np.float32)


def _read_npy(path: str) -> np.ndarray:
    try:
        raw = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as err:
        raise FormatError(f"not a numpy .npy depth array ({type(err).__name__})",
                          source=path) from None
    if not isinstance(raw, np.ndarray) or raw.ndim != 2 or raw.dtype.kind not in "fiu":
        raise FormatError("depth .npy must hold one 2-D numeric array", source=path)
    return raw


def _read_png16(path: str) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as img:
            if img.mode not in ("I;16", "I;16B", "I;16L", "I"):
                raise FormatError(f"depth PNG must be 16-bit single-channel, not mode {img.mode}",
                                  source=path)
            raw = np.asarray(img).astype(np.int64)
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
        raise FormatError("not a PNG depth image", source=path) from None
    return raw


def save_depth_png(path: str | os.PathLike, depth: np.ndarray) -> None:
    """Depth in metres to a 16-bit PNG in millimetres (0: no reading)."""
    from PIL import Image

    mm = np.nan_to_num(depth * 1000.0, nan=0.0, posinf=0.0)
    Image.fromarray(np.clip(mm + 0.5, 0, 65535).astype(np.uint16)).save(str(path))


def load_camera(path: str | None, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """K and T_world_cam from a camera file; the head camera's (at ``size``) for what it lacks."""
    head = camera.head_camera(size)
    K, pose = camera.intrinsics(head), camera.cam_to_world(head)
    if path is None:
        return K, pose
    data = _read_mapping(path)
    try:
        K = _intrinsics_of(data, K)
        pose = _pose_of(data, head, pose)
    except (KeyError, TypeError, ValueError) as err:
        raise FormatError(f"bad camera file: {err}", source=path) from None
    if K[0, 0] <= 0 or K[1, 1] <= 0 or not np.all(np.isfinite(K)) or not np.all(np.isfinite(pose)):
        raise FormatError("bad camera file: focal lengths must be positive and finite",
                          source=path)
    return K, pose


def _read_mapping(path: str) -> dict:
    import yaml

    require_file(path, "camera file")
    try:
        text = Path(path).read_text()
        data = json.loads(text) if path.lower().endswith(".json") else yaml.safe_load(text)
    except (OSError, UnicodeDecodeError, ValueError, yaml.YAMLError) as err:
        first = str(err).strip().splitlines()[0][:120] if str(err).strip() else type(err).__name__
        raise FormatError(f"not a YAML/JSON camera file ({first})", source=path) from None
    if not isinstance(data, dict):
        raise FormatError("a camera file is a mapping (fx, fy, cx, cy or K; pose optional)",
                          source=path)
    return data


def _intrinsics_of(data: dict, default: np.ndarray) -> np.ndarray:
    if "K" in data:
        K = np.array(data["K"], dtype=float)
        if K.shape != (3, 3):
            raise ValueError(f"K must be 3x3, not {list(K.shape)}")
        return K
    keys = ("fx", "fy", "cx", "cy")
    if not any(k in data for k in keys):
        return default
    missing = [k for k in keys if k not in data]
    if missing:
        raise ValueError(f"missing {', '.join(missing)}")
    fx, fy, cx, cy = (float(data[k]) for k in keys)
    return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=float)


def _pose_of(data: dict, head: camera.CameraPose, default: np.ndarray) -> np.ndarray:
    if "T_world_cam" in data:
        T = np.array(data["T_world_cam"], dtype=float)
        if T.shape != (4, 4):
            raise ValueError(f"T_world_cam must be 4x4, not {list(T.shape)}")
        return T
    if "eye" in data or "target" in data:
        eye = tuple(float(v) for v in data.get("eye", head.eye))
        target = tuple(float(v) for v in data.get("target", head.target))
        if len(eye) != 3 or len(target) != 3:
            raise ValueError("eye and target are [x, y, z]")
        return camera.cam_to_world(camera.CameraPose(eye, target, head.fov, head.size))
    return default
