"""The RGB-D frame on disk: ``scene.png`` (the RGB image a person looks at) and, next to it,
``scene.npz`` (the sidecar: same stem, ``.npz``), a numpy archive with

* ``format`` = "lesample-frame", ``version`` = 1
* ``depth``: (H, W) float32, metric depth along the optical axis, metres
* ``instances``: (H, W) int32, 0 background, k > 0 the k-th entry of ``names``
* ``names``: the instance ids (the scene's item ids: arbitrary labels, no class)
* ``K``: 3x3 pinhole intrinsics (pixels); ``T_world_cam``: 4x4 camera-to-world pose (OpenCV
  camera axes: x right, y down, z forward; world: metres, z up)
* ``box_slots``: the tote's number of floor slots (the task's, needed for the belief)
* ``rgb_crc32``: checksum of the PNG's pixels, so a sidecar from another capture is caught

It holds no class labels. Reading checks every field and names the file on error.
"""

from __future__ import annotations

import io
import os
import zipfile
import zlib
from pathlib import Path

import numpy as np

from lesample.detector.camera import Frame
from lesample.errors import FileError, FormatError
from lesample.fileio import check_header, require_file, write_files

MAX_PIXELS = 4096 * 4096  # the head camera renders far fewer
FORMAT = "lesample-frame"
VERSION = 1
# what numpy raises for a damaged archive
READ_ERRORS = (OSError, ValueError, EOFError, KeyError, zlib.error, zipfile.BadZipFile)


def sidecar_path(image: str | os.PathLike) -> Path:
    return Path(image).with_suffix(".npz")


def _crc(rgb: np.ndarray) -> int:
    return zlib.crc32(np.ascontiguousarray(rgb, dtype=np.uint8).tobytes())


def save_frame(path: str | os.PathLike, frame: Frame, box_slots: int) -> Path:
    """Write the PNG and its sidecar (together, atomically); returns the sidecar's path."""
    from PIL import Image

    path, side = Path(path), sidecar_path(path)
    if path.suffix.lower() != ".png":
        raise FileError("the image must be a .png file", source=str(path))
    png = io.BytesIO()
    Image.fromarray(frame.rgb).save(png, format="PNG")
    arrays = io.BytesIO()
    np.savez_compressed(arrays, format=FORMAT, version=VERSION, depth=frame.depth.astype(np.float32),
                        instances=frame.instances.astype(np.int32), names=np.array(frame.names),
                        K=frame.K, T_world_cam=frame.T_world_cam, box_slots=box_slots,
                        rgb_crc32=_crc(frame.rgb))
    write_files({path: png.getvalue(), side: arrays.getvalue()})  # both or neither
    return side


def load_rgb(path: str | os.PathLike) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    source = str(path)
    require_file(source, "image file")
    try:
        with Image.open(source) as img:
            width, height = img.size  # from the header: nothing decoded yet
            if width * height > MAX_PIXELS:
                raise FormatError(f"image of {width} x {height} pixels, more than this "
                                  f"detector reads ({MAX_PIXELS} pixels)", source=source)
            rgb = np.asarray(img.convert("RGB"))
    except Image.DecompressionBombError:
        raise FormatError(f"image larger than this detector reads ({MAX_PIXELS} pixels)",
                          source=source) from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
        raise FormatError("not an image (PNG expected)", source=source) from None
    return rgb


def _field(data, key: str, source: str, shape: tuple | None = None) -> np.ndarray:
    if key not in data.files:
        raise FormatError(f"sidecar lacks {key!r}", source=source)
    value = data[key]
    if shape is not None and value.shape != shape:
        raise FormatError(f"sidecar {key!r} has shape {value.shape}, expected {shape}", source=source)
    return value


def load_frame(path: str | os.PathLike) -> tuple[Frame, int]:
    """The frame of ``path`` (PNG) and its sidecar, and the task's box slots."""
    rgb = load_rgb(path)
    side = str(sidecar_path(path))
    if not Path(side).is_file():
        raise FileError(f"no sidecar for {path} (expected the depth and masks here)", source=side)
    try:
        data = np.load(side, allow_pickle=False)
    except READ_ERRORS as err:
        raise FormatError(f"not a numpy .npz sidecar ({type(err).__name__})", source=side) from None
    with data:
        try:
            return _parse(data, rgb, side, str(path))
        except READ_ERRORS as err:
            raise FormatError(f"corrupt sidecar ({type(err).__name__})", source=side) from None


def _parse(data, rgb: np.ndarray, side: str, image: str) -> tuple[Frame, int]:
    check_header({"format": str(_field(data, "format", side)),
                  "version": int(_field(data, "version", side))}, FORMAT, VERSION, side,
                 "lesample frame sidecar")
    hw = rgb.shape[:2]
    depth = _field(data, "depth", side, hw).astype(np.float32)
    instances = _field(data, "instances", side, hw).astype(np.int32)
    names = tuple(str(n) for n in _field(data, "names", side))
    if int(_field(data, "rgb_crc32", side)) != _crc(rgb):
        raise FormatError(f"sidecar does not belong to {image} (its pixels differ)", source=side)
    if instances.min() < 0 or instances.max() > len(names) or not np.all(np.isfinite(depth)):
        raise FormatError("sidecar masks name unknown instances, or depth is not finite",
                          source=side)
    frame = Frame(rgb.copy(), depth, instances, names, _field(data, "K", side, (3, 3)).astype(float),
                  _field(data, "T_world_cam", side, (4, 4)).astype(float))
    return frame, int(_field(data, "box_slots", side))
