"""``lesample report``: a bench results file to a Markdown report with tables and figures."""

from __future__ import annotations

from pathlib import Path

import click

from lesample.cli.common import OutputFolder, exit_codes


@click.command(epilog=exit_codes(31))
@click.argument("results")
@click.option("-o", "--output", type=OutputFolder("report.md"), default="report",
              show_default=True, help="Directory for report.md and the PNG figures.")
@click.option("--command", "command", default=None,
              help="The bench command to quote (default: rebuilt from the records).")
@click.option("--no-figures", is_flag=True, help="Only the Markdown tables.")
def report(results: str, output: str, command: str | None, no_figures: bool) -> None:
    """Table I (mean ± sd beside the paper's numbers), the H sweep, the paper's claims checked
    per noise model, and PNG figures in the style of Figs. 5-7 and 9.

    \b
    Example:  lesample report results/symbolic.jsonl -o results/report
    """
    from lesample.errors import FormatError
    from lesample.experiment.results import ResultsFile
    from lesample.fileio import write_files
    from lesample.report.document import document
    from lesample.report.tables import rows

    out = Path(output)
    results_file = ResultsFile(results)
    records = results_file.runs()
    if not rows(records):
        raise FormatError("no finished episodes", source=results)
    pngs = {}
    if not no_figures:
        from lesample.report.figures import figures
        pngs = figures(rows(records), out)
    text = document(records, results, list(pngs), command)
    write_files({out / "report.md": text, **pngs})  # all of them or none
    if results_file.torn:
        click.echo(f"report: {results}: line {results_file.torn_line} is incomplete (a bench "
                   "still writing, or one cut short); left out", err=True)
    click.echo(f"report: {out / 'report.md'} and {len(pngs)} figures", err=True)
