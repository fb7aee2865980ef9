"""``lesample report``: a bench results file to a Markdown report with tables and figures."""

from __future__ import annotations

from pathlib import Path

import click

from lesample.cli.common import EXIT_CODES_EPILOG


@click.command(epilog=EXIT_CODES_EPILOG)
@click.argument("results")
@click.option("-o", "--output", default="report", show_default=True,
              help="Directory for report.md and the PNG figures.")
@click.option("--command", "command", default=None,
              help="The bench command to quote (default: rebuilt from the records).")
@click.option("--no-figures", is_flag=True, help="Only the Markdown tables.")
def report(results: str, output: str, command: str | None, no_figures: bool) -> None:
    """Table I (mean ± sd beside the paper's numbers), the H sweep, the paper's claims checked
    per noise model, and PNG figures in the style of Figs. 5-7 and 9.

    Example:  lesample report results/symbolic.jsonl -o results/report
    """
    from lesample.errors import FormatError
    from lesample.experiment.results import ResultsFile
    from lesample.fileio import write_text
    from lesample.report.document import document
    from lesample.report.tables import rows

    records = ResultsFile(results).runs()
    if not rows(records):
        raise FormatError("no finished episodes", source=results)
    out = Path(output)
    figures = []
    if not no_figures:
        from lesample.report.figures import write_figures
        figures = write_figures(rows(records), out)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "report.md", document(records, results, figures, command))
    click.echo(f"report: {out / 'report.md'} and {len(figures)} figures", err=True)
