"""Depth as the segmenter sees it: each pixel's height above the table plane, fitted by
RANSAC on the back-projected depth (camera frame, so no camera pose is needed); the
height's steps, where one surface occludes another; and the split of a found instance whose
horizontal faces stand at clearly different heights (``split_levels``)."""

from __future__ import annotations

import numpy as np

HEIGHT_SCALE = 10.0  # metres -> decimetres
# A step in the height channel: neighbours this far apart (decimetres: 1 cm) and twice as
# far as either next pair (a steep face rises steadily; an occluding edge jumps)
STEP = 0.1
STEP_RATIO = 2.0
PLANE_TOL = 0.012  # metres: the tote's floor (8 mm up) counts as table, for the height map
MIN_PLANE_SHARE = 0.05  # the table holds at least this share of the seen area


def fit_table_plane(depth: np.ndarray, K: np.ndarray, rng: np.random.Generator | None = None,
                    iterations: int = 150) -> tuple[np.ndarray, float] | None:
    """The table plane ``n . p = d`` (camera frame, ``n`` pointing towards the camera) fitted
    by RANSAC to the back-projected depth: among the planes facing the camera from above, the
    one holding the largest metric area within ``PLANE_TOL`` (each point weighted by its depth
    squared, so the robot's own torso right under the camera does not win). None when no
    plane holds enough."""
    rng = rng or np.random.default_rng(0)
    pts = _camera_points(depth, K, step=8)
    if len(pts) < 100:
        return None
    area = pts[:, 2] ** 2  # a pixel sees an area growing with depth squared: score metric area
    trios = rng.integers(0, len(pts), size=(iterations, 3))
    first = pts[trios[:, 0]]
    n = np.cross(pts[trios[:, 1]] - first, pts[trios[:, 2]] - first)
    norm = np.linalg.norm(n, axis=1)
    ok = norm >= 1e-9
    n, first = n[ok] / norm[ok, None], first[ok]
    n[n[:, 1] > 0] *= -1  # camera y points down: the table's normal points up, to -y
    facing = n[:, 1] <= -0.3  # else a wall, not a table, seen from above
    n, first = n[facing], first[facing]
    if not len(n):
        return None
    d = np.einsum("ij,ij->i", n, first)
    scores = area @ (np.abs(pts @ n.T - d) < PLANE_TOL)  # every plane's area at once
    k = int(np.argmax(scores))
    if scores[k] < MIN_PLANE_SHARE * area.sum():
        return None
    n, d = n[k], float(d[k])
    inliers = pts[np.abs(pts @ n - d) < PLANE_TOL]
    centre = inliers.mean(axis=0)  # least-squares refinement on the inliers
    _, _, vt = np.linalg.svd(inliers - centre, full_matrices=False)
    n = vt[2] if vt[2][1] < 0 else -vt[2]
    return n, float(n @ centre)


def _camera_points(depth: np.ndarray, K: np.ndarray, step: int = 1) -> np.ndarray:
    h, w = depth.shape
    v, u = np.mgrid[0:h:step, 0:w:step]
    z = depth[::step, ::step]
    ok = np.isfinite(z) & (z > 0.05) & (z < 4.0)
    z, u, v = z[ok], u[ok], v[ok]
    return np.stack([(u + 0.5 - K[0, 2]) * z / K[0, 0], (v + 0.5 - K[1, 2]) * z / K[1, 1], z], 1)


def height_map(depth: np.ndarray, K: np.ndarray) -> np.ndarray | None:
    """Each pixel's height above the fitted table plane, metres (0 where depth is missing);
    None when no table plane is found."""
    plane = fit_table_plane(depth, K)
    if plane is None:
        return None
    n, d = plane
    h, w = depth.shape
    # n . (x, y, z) with x = (u - cx) z / fx, y = (v - cy) z / fy: z times a per-pixel factor
    cols = (n[0] * (np.arange(w, dtype=np.float32) + 0.5 - K[0, 2]) / K[0, 0]).astype(np.float32)
    rows = (n[1] * (np.arange(h, dtype=np.float32) + 0.5 - K[1, 2]) / K[1, 1]).astype(np.float32)
    z = depth.astype(np.float32)
    height = z * (rows[:, None] + cols[None, :] + np.float32(n[2])) - np.float32(d)
    ok = np.isfinite(z) & (z > 0.05) & (z < 4.0)
    return np.where(ok, height, np.float32(0.0))



def height_channel(height: np.ndarray) -> np.ndarray:
    """The network's height input: metres above the table in decimetres, clipped."""
    return np.clip(height * HEIGHT_SCALE, -0.5, 3.0)


def height_steps(channel: np.ndarray) -> np.ndarray:
    """1 at both pixels of each step in the height channel (``STEP``, down the image or
    across it; over the last two axes, so a batch at once), else 0: where one surface
    occludes another, as a box's front edge hides the item it rests on. The network is given
    these edges: from the height alone it did not find them (short trainings, three seeds:
    validation F1 with depth 0.856 -> 0.865, the lower items of stacks 0.481 -> 0.499)."""
    across, down = steps_by_axis(channel)
    return np.maximum(across, down)


def steps_by_axis(channel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``height_steps`` across the image (between neighbours in a row) and down it, apart."""
    x = channel.astype(np.float32)
    return steps_along_rows(x), steps_along_rows(x.swapaxes(-1, -2)).swapaxes(-1, -2)


def steps_along_rows(x: np.ndarray) -> np.ndarray:
    """``height_steps`` across the last axis only."""
    rise = np.abs(np.diff(x, axis=-1))
    beside = np.maximum(np.concatenate([rise[..., :1], rise[..., :-1]], -1),  # the pair before
                        np.concatenate([rise[..., 1:], rise[..., -1:]], -1))  # and after
    step = (rise > STEP) & (rise > STEP_RATIO * beside)
    steps = np.zeros(x.shape, np.float32)
    steps[..., 1:] = step  # the pixel after the step
    steps[..., :-1] = np.maximum(steps[..., :-1], step)  # and the one before
    return steps


# --- split an instance whose top faces stand at different heights ------------------------

# FLAT chosen on the 120 validation renders (F1 with depth 0.865 at 0.002, 0.871 at 0.003);
# MIN_FACE 100 with MIN_FACE_SHARE 0.04 scored 0.878 there but broke s5's towers in the loop.
FLAT = 0.003  # metres of height per pixel: below this a pixel is on a horizontal face
LEVEL_GAP = 0.02  # faces this far apart in height are tops of different objects
MIN_FACE = 60  # pixels of a face that counts ...
MIN_FACE_SHARE = 0.08  # ... and this share of its instance


def split_levels(instances: np.ndarray, height: np.ndarray,
                 flat: np.ndarray | None = None) -> np.ndarray:
    """Each instance whose horizontal faces (pixels where the height barely changes:
    ``flat``, ``flat_pixels`` when not given) form separate regions at clearly different
    heights is split, every pixel joining its nearest face: a box lying on another of its
    colour, which the network may see as one."""
    from scipy import ndimage

    flat = flat_pixels(height) if flat is None else flat
    out = instances.copy()
    next_label = int(instances.max()) + 1
    for k, box in enumerate(ndimage.find_objects(instances), 1):
        if box is None:
            continue
        mine = instances[box] == k
        faces, groups = face_levels(mine, height[box], flat[box])
        if len(groups) < 2:
            continue
        seeds = np.zeros(mine.shape, np.int32)
        for g, members in enumerate(groups, 1):
            seeds[np.isin(faces, members)] = g
        _, (iy, ix) = ndimage.distance_transform_edt(seeds == 0, return_indices=True)
        nearest = seeds[iy, ix]
        region = out[box]
        for g in range(2, len(groups) + 1):
            region[mine & (nearest == g)] = next_label
            next_label += 1
    return out


def flat_pixels(height: np.ndarray) -> np.ndarray:
    """Where the height barely changes between a pixel's neighbours (``FLAT``): the pixels
    of horizontal faces."""
    gv = np.zeros_like(height)
    gu = np.zeros_like(height)
    gv[1:-1] = np.abs(height[2:] - height[:-2]) / 2
    gu[:, 1:-1] = np.abs(height[:, 2:] - height[:, :-2]) / 2
    return np.maximum(gv, gu) < FLAT


def face_levels(mine: np.ndarray, height: np.ndarray,
                flat: np.ndarray) -> tuple[np.ndarray, list[list[int]]]:
    """The horizontal faces of the instance ``mine`` (labelled, over the same window as
    ``height`` and ``flat``) and those large enough to count, grouped by height: one group
    per level, lowest first."""
    from scipy import ndimage

    faces, n = ndimage.label(mine & flat)
    sizes = np.bincount(faces.ravel())
    levels = [(float(np.median(height[faces == f])), f) for f in range(1, n + 1)
              if sizes[f] >= max(MIN_FACE, MIN_FACE_SHARE * mine.sum())]
    return faces, _height_groups(levels)


def _height_groups(levels: list[tuple[float, int]]) -> list[list[int]]:
    groups: list[list[int]] = []
    last = None
    for h, f in sorted(levels):
        if last is None or h - last > LEVEL_GAP:
            groups.append([])
        groups[-1].append(f)
        last = h
    return groups
