"""``lesample scene``: scene files; ``scene generate`` writes a random, solvable one."""

from __future__ import annotations

import click

from lesample.cli.common import EXIT_CODES_EPILOG, output_option


@click.group(epilog=EXIT_CODES_EPILOG, invoke_without_command=True)
@click.pass_context
def scene(ctx: click.Context) -> None:
    """Scene files (the YAML that 'loop --scene' and 'perceive --scene' read).

    Example:  lesample scene generate --items 20 --heavy 9 --slots 3x3 --stacks 3 --seed 1 -o s20.yaml
    """
    if ctx.invoked_subcommand is None:  # nothing asked: the help, as for --help (exit 0)
        click.echo(ctx.get_help())


@scene.command(epilog=EXIT_CODES_EPILOG)
@click.option("--items", type=int, required=True, help="Number of items, 1..50.")
@click.option("--heavy", type=int, default=None,
              help="How many are heavy, 1..min(items, slots) [default: 9 of 20, as the "
                   "paper's authors, capped at the slots].")
@click.option("--slots", default="3x3", show_default=True,
              help="Box floor slots: rows x columns (3x3, each 1..5) or a count (9, 1..25).")
@click.option("--stacks", type=int, default=2, show_default=True,
              help="The highest a stack on the table may be, 1..4 (each stack's height is "
                   "drawn from 1..this).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of every choice.")
@click.option("--name", default=None, help="The scene's name [default: generated-N-SEED].")
@click.option("--physical", is_flag=True,
              help="Lay it out for the physical world: stacks reordered (or split) to stand, "
                   "positions on the table within reach and in the head camera's view, clear "
                   "of each other, kept only when the simulator settles it as written "
                   "(up to 9 slots; a few seconds).")
@output_option(help="Scene YAML ('-' for stdout).")
def generate(items: int, heavy: int | None, slots: str, stacks: int, seed: int,
             name: str | None, physical: bool, output: str) -> None:
    """Write a random scene that is valid and solvable: heavy items at most one per box
    slot, and at least one for the light items to rest on.

    Example:  lesample scene generate --items 50 --heavy 9 --slots 3x3 --stacks 4 --seed 2 -o s50.yaml

    Example:  lesample scene generate --items 20 --heavy 9 --slots 3x3 --stacks 3 --seed 1 --physical -o s20.yaml
    """
    from lesample.core.catalogue import default_catalogue
    from lesample.core.generate import SceneSpec, generate as generate_scene, parse_slots
    from lesample.core.scene import dump_scene, parse_scene, scene_dict
    from lesample.fileio import write_text
    from lesample.sim import layout

    grid = parse_slots(slots)
    if physical:
        _check_physical_grid(slots, grid)
    if heavy is None:
        heavy = max(1, min(round(items * 9 / 20), grid[0] * grid[1], items))
    spec = SceneSpec(items, heavy, grid, stacks, seed)
    catalogue = default_catalogue()
    made = generate_scene(spec, catalogue, _table_area(layout), name)
    header = (f"# Generated: lesample scene generate --items {items} --heavy {heavy} "
              f"--slots {grid[0]}x{grid[1]} --stacks {stacks} --seed {seed}"
              f"{' --physical' if physical else ''}\n")
    if physical:
        from lesample.sim.scene_layout import check_layout, physical_scene

        made, layout_seed = physical_scene(made, seed, catalogue)
        check_layout(made, catalogue)
        header += f"# Physical layout: seed {layout_seed}; positions in the table frame, metres.\n"
    parse_scene(scene_dict(made), "<generated>", catalogue)  # the reader's own checks
    write_text(output, header + dump_scene(made))


def _check_physical_grid(text: str, grid: tuple[int, int]) -> None:
    from lesample.errors import BadArgument
    from lesample.sim.scene_layout import tote_mismatch

    why = tote_mismatch(grid[0] * grid[1], grid)
    if why:
        raise BadArgument(f"--slots {text} with --physical: {why}")


def _table_area(layout):
    """The table beside the tote, in the table frame, from the physical world's layout."""
    from lesample.core.generate import TableArea

    half_x = layout.TABLE_SIZE[0] / 2 - 0.05
    box_y = layout.BOX_OUTER[1] / 2 + 0.06
    edge_y = layout.TABLE_SIZE[1] / 2 - 0.04
    return TableArea((-half_x, half_x), ((-edge_y, -box_y), (box_y, edge_y)))
