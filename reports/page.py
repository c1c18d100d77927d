"""The report's page: its summary (verdict, failures, missing items, headlines), its sections'
HTML, figures and CSVs, and the names every section shares."""

from __future__ import annotations

import base64
import html
import io
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from sampler_uvm.dut import model  # noqa: E402
from sampler_uvm.reports import results  # noqa: E402

REPORTS_DIR = Path(__file__).resolve().parent
CONFIG_NAMES = [config.name for config in model.CONFIGS.values()]
# the test that records each result, for the "not recorded" lines
PRODUCERS = {
    "sampling": "tests/test_sampling_rtl.py",
    "chi2": "tests/test_chi2.py -k rtl",
    "pulled_back": "tests/test_sample_discrepancy.py -k rtl",
    "config_sweep": "tests/test_config_sweep.py -k sweep_table",
    "convergence": "tests/test_convergence.py -k rtl",
    "bias": "tests/test_accuracy.py -k bias_within_target",
    "stability": "tests/test_stability.py -k gate_slice",
    "support": "tests/test_support.py -k rounding",
    "scrambles": "tests/test_scrambles.py -k converge_like_owen",
    results.OUTCOMES: "the test suite (nox -s ci, or nox -s regression)",
}


@dataclass
class Summary:
    """What the top of the report says: failures, missing inputs, headline figures."""

    failures: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    headlines: list[tuple[str, str]] = field(default_factory=list)

    @property
    def verdict(self) -> str:
        return "FAIL" if self.failures else "INCOMPLETE" if self.missing else "PASS"


class Report:
    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.sections: list[str] = []
        self.summary = Summary()
        out_dir.mkdir(parents=True, exist_ok=True)

    def figure(self, name: str, fig, table: pd.DataFrame, caption: str) -> None:
        """Inline the figure and write its numbers to name.csv."""
        table.to_csv(self.out_dir / f"{name}.csv", index=False)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        data = base64.b64encode(buffer.getvalue()).decode()
        self.sections.append(f'<figure><img alt="{html.escape(name)}" src="data:image/png;base64,'
                             f'{data}"><figcaption>{html.escape(caption)} '
                             f'(numbers: {name}.csv)</figcaption></figure>')

    def heading(self, text: str) -> None:
        self.sections.append(f"<h2>{html.escape(text)}</h2>")

    def table(self, frame: pd.DataFrame) -> None:
        self.sections.append(frame.to_html(index=False, escape=True, border=0))

    def text(self, text: str) -> None:
        self.sections.append(f"<p>{html.escape(text)}</p>")

    def provenance(self, data: dict[str, Any]) -> None:
        self.text(f"Recorded by {data['test']} (seed {data['seed']}); reproduce: "
                  f"{data['reproduce']}")

    def result(self, name: str, producer: str) -> dict[str, Any] | None:
        """A recorded result, or None with the section and the summary saying it is missing."""
        data = results.read(name)
        if data is None:
            self.summary.missing.append(f"{name}: not recorded (python -m pytest "
                                        f"{PRODUCERS[producer]})")
            self.text(f"Not recorded in {results.results_dir()}: run python -m pytest "
                      f"{PRODUCERS[producer]}.")
        return data

    def write(self, title: str) -> Path:
        summary = self.summary
        colour = {"PASS": "#2e7d32", "FAIL": "#c62828", "INCOMPLETE": "#ef6c00"}[summary.verdict]
        items = ([("FAIL", f) for f in summary.failures] + [("MISSING", m)
                                                             for m in summary.missing]
                 + [("WARNING", w) for w in summary.warnings])
        listed = "".join(f"<li><b>{kind}</b> {html.escape(text)}</li>" for kind, text in items)
        headlines = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                            for k, v in summary.headlines)
        top = (f'<div class="summary"><p class="verdict" style="color:{colour}">Verdict: '
               f"{summary.verdict}</p>{f'<ul>{listed}</ul>' if listed else ''}"
               f"<table>{headlines}</table></div>")
        page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ font-family: sans-serif; margin: 2em; max-width: 70em; }}
table {{ border-collapse: collapse; margin-bottom: 1.5em; }}
td, th {{ border: 1px solid #999; padding: 2px 6px; font-size: 12px; }}
img {{ max-width: 100%; }} figcaption {{ font-size: 12px; color: #444; }}
.summary {{ border: 2px solid #999; padding: 0.5em 1em; margin-bottom: 2em; }}
.verdict {{ font-size: 1.6em; font-weight: bold; margin: 0.2em 0; }}</style></head>
<body><h1>{html.escape(title)}</h1>{top}{''.join(self.sections)}</body></html>
"""
        path = self.out_dir / "index.html"
        path.write_text(page)
        return path


def git_revision() -> str:
    result = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=REPORTS_DIR)
    return result.stdout.strip() or "unknown"
