"""``lesample capture``: the head camera's RGB-D frame of a scene, as PNG plus sidecar."""

from __future__ import annotations

import click

from lesample.cli.common import OUTPUT, exit_codes


@click.command(epilog=exit_codes(31, 42))
@click.option("--scene", "scene_path", required=True,
              help="Scene YAML, or a shipped scene's name (s1 ... s5).")
@click.option("--state", "state_path", default=None,
              help="A later state of the scene (a scene file written by --state-out) to "
                   "render instead of the scene's initial arrangement.")
@click.option("-o", "--output", type=OUTPUT, required=True, help="The PNG to write; the sidecar goes next "
              "to it with the suffix .npz.")
def capture(scene_path: str, state_path: str | None, output: str) -> None:
    """Render the robot's head camera: RGB to a PNG, and a sidecar (.npz) with metric depth,
    class-agnostic instance masks (the item ids), the intrinsics K and the camera pose.

    \b
    Example:  lesample capture --scene s1 -o s1.png   (writes s1.png and s1.npz)
    """
    from lesample.core.catalogue import default_catalogue
    from lesample.detector.frame import save_frame
    from lesample.detector.model import capture as render_head
    from lesample.core.scene import load_scene
    from lesample.sim.static_world import camera_world

    from lesample.detector.frame import sidecar_path
    from lesample.errors import FileError
    from lesample.fileio import check_output

    if not output.lower().endswith(".png"):
        raise FileError("the image must be a .png file", source=output)
    check_output(sidecar_path(output))  # both outputs judged before the render
    catalogue = default_catalogue()
    scene = load_scene(state_path or scene_path, catalogue)
    world = camera_world(scene, catalogue)
    try:
        frame = render_head(world)
    finally:
        world.close()
    side = save_frame(output, frame, scene.box_slots)
    click.echo(f"wrote {output} and {side}", err=True)
