"""``lesample show``: a picture of a scene, without running anything."""

from __future__ import annotations

import click

from lesample.cli.common import exit_codes, output_option


@click.command(epilog=exit_codes(31, 42))
@click.argument("scene_path", metavar="SCENE")
@output_option(help="The PNG to write.", required=True)
def show(scene_path: str, output: str) -> None:
    """Render SCENE (a scene YAML, a --state-out file, or s1 ... s5) from the camera that
    'loop --record' films with: the table, the tote and the items, to a PNG.

    \b
    Example:  lesample show s3 -o s3.png
    """
    import io

    from PIL import Image

    from lesample.core.catalogue import default_catalogue
    from lesample.core.scene import load_scene
    from lesample.errors import FileError
    from lesample.fileio import write_bytes
    from lesample.sim.recording import EYE, TARGET, render
    from lesample.sim.static_world import camera_world

    if output != "-" and not output.lower().endswith(".png"):
        raise FileError("expected a .png file", source=output)
    catalogue = default_catalogue()
    world = camera_world(load_scene(scene_path, catalogue), catalogue)
    try:
        image = render(world.client, EYE, TARGET)
    finally:
        world.close()
    png = io.BytesIO()
    Image.fromarray(image).save(png, format="PNG")
    write_bytes(output, png.getvalue())
