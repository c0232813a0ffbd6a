"""References the harness judges results against: analytical laminar profiles, turbulent
correlations and the source paper's Tables 1-3 (``paper_tables.yaml``, with source notes)."""

from pathlib import Path

import yaml

PAPER_TABLES_PATH = Path(__file__).with_name("paper_tables.yaml")


def paper_tables():
    """Tables 1-3 of Yang et al. 2024 and the project's interpretations, as a dict."""
    with open(PAPER_TABLES_PATH) as fh:
        return yaml.safe_load(fh)
