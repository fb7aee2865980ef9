"""From a results file to the report: tables (Table I, the H sweep), the paper's claims
checked, the figures, and the Markdown document."""
