"""pybullet bodies for the grocery world, built from primitives (pybullet ships no YCB meshes):
each item is a box or a cylinder with its catalogue size, mass and colour, and a label band."""

from __future__ import annotations

from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # noqa: E305 (without its banner on stderr)

from lesample.core.catalogue import ItemClass

LABEL_HEIGHT = 0.45  # the label band covers this fraction of an item's height
LABEL_INSET = 0.002  # metres the band stands proud of the body, so it renders on top


def _shape(client: int, item: ItemClass, kind: str, scale: float = 1.0,
           height: float | None = None) -> int:
    sx, sy, sz = item.size
    sz = height if height is not None else sz
    create = p.createCollisionShape if kind == "collision" else p.createVisualShape
    colour = {} if kind == "collision" else {"rgbaColor": item.rgba}
    if item.shape == "cylinder":
        key = "height" if kind == "collision" else "length"
        return create(p.GEOM_CYLINDER, radius=scale * sx / 2, **{key: sz}, physicsClientId=client,
                      **colour)
    return create(p.GEOM_BOX, halfExtents=[scale * sx / 2, scale * sy / 2, sz / 2],
                  physicsClientId=client, **colour)


def _visual(client: int, item: ItemClass) -> int:
    if item.label_rgba is None:
        return _shape(client, item, "visual")
    sx, sy, sz = item.size
    band = LABEL_HEIGHT * sz
    if item.shape == "cylinder":
        return p.createVisualShapeArray(
            shapeTypes=[p.GEOM_CYLINDER, p.GEOM_CYLINDER],
            radii=[sx / 2, sx / 2 + LABEL_INSET], lengths=[sz, band],
            rgbaColors=[item.rgba, item.label_rgba], physicsClientId=client)
    return p.createVisualShapeArray(
        shapeTypes=[p.GEOM_BOX, p.GEOM_BOX],
        halfExtents=[[sx / 2, sy / 2, sz / 2],
                     [sx / 2 + LABEL_INSET, sy / 2 + LABEL_INSET, band / 2]],
        rgbaColors=[item.rgba, item.label_rgba], physicsClientId=client)


def create_item(client: int, item: ItemClass, position, orientation=(0, 0, 0, 1),
                lateral_friction: float = 0.8) -> int:
    """A dynamic body for ``item`` with its centre at ``position``."""
    body = p.createMultiBody(baseMass=item.mass,
                             baseCollisionShapeIndex=_shape(client, item, "collision"),
                             baseVisualShapeIndex=_visual(client, item),
                             basePosition=list(position), baseOrientation=list(orientation),
                             physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=lateral_friction, physicsClientId=client)
    return body


def create_box_body(client: int, half_extents, position, rgba, mass: float = 0.0) -> int:
    """A static (mass 0) or dynamic cuboid: tables, walls, the tote's panels."""
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half_extents), physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba),
                              physicsClientId=client)
    return p.createMultiBody(baseMass=mass, baseCollisionShapeIndex=col,
                             baseVisualShapeIndex=vis, basePosition=list(position),
                             physicsClientId=client)
