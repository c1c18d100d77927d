"""The stability maps of every sampling method."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report
from sampler_uvm.stats import stability


def _method_heat_maps(cells: pd.DataFrame, names: list[str], measure: str,
                      limits: tuple[float, float] | None = None):
    """One panel per method: log10 of the measure over alpha (x) and view angle (y), white
    where it is 0 or not measured; limits fix the colour scale."""
    columns = 5
    rows = -(-len(names) // columns)
    alphas = sorted(cells["alpha"].unique())
    views = sorted(cells["view_degrees"].unique())
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.6 * rows), squeeze=False,
                             sharex=True, sharey=True)
    vmin, vmax = limits if limits else (None, None)
    for ax, name in zip(axes.flat, names, strict=False):
        own = cells[cells["method"] == name].pivot(index="view_degrees", columns="alpha",
                                                   values=measure)
        values = own.reindex(index=views, columns=alphas).to_numpy(dtype=float)
        with np.errstate(divide="ignore"):
            shown = np.log10(np.where(values > 0, values, np.nan))
        image = ax.imshow(shown, aspect="auto", origin="lower", cmap="magma", vmin=vmin,
                          vmax=vmax)
        ax.set_title(name, fontsize=8)
        ax.set_xticks(range(len(alphas)), [f"{a:.0e}" for a in alphas], fontsize=6,
                      rotation=90)
        ax.set_yticks(range(len(views)), [f"{v:g}" for v in views], fontsize=6)
        fig.colorbar(image, ax=ax)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    fig.supxlabel("alpha")
    fig.supylabel("view angle (degrees)")
    return fig


def stability_section(report: Report) -> None:
    """The maps of nox -s stability where that ran, else the gate's slice."""
    report.heading("Where methods fail: stability maps")
    data = results.read("stability_full") or report.result("stability_gate", "stability")
    if data is None:
        return
    cells = pd.DataFrame(data["cells"])
    names = list(data["methods"])
    for measure in stability.MEASURES:
        report.figure(f"stability_{measure}", _method_heat_maps(cells, names, measure),
                      cells[["method", "alpha", "view_degrees", measure]],
                      f"log10 of {measure} ({stability.FAILURE_RULES[measure][1]}; white: 0 "
                      f"or not measured), {data['grid']} grid, seed {data['seed']}")
    chi2 = pd.DataFrame(data["chi2"])
    report.figure("stability_chi2", _method_heat_maps(chi2, names, "p_value", (-6, 0)), chi2,
                  f"log10 of the chi-square p-value of {int(chi2['samples'].iloc[0])} samples "
                  "against each mapping's own density (clipped at -6)")
    failures = pd.DataFrame(data["failures"])
    report.text(f"Where each method fails ({data['grid']} grid): the failing cells of each "
                "measure, the region they cover and the first values (the largest alpha, the "
                "smallest view angle) at which the failure appears. Views above 90 degrees are "
                "below the horizon, where the VNDF is not defined (the caller flips or rejects).")
    report.table(failures)
    report.summary.headlines.append((
        "stability", f"{len(failures)} failure regions over {len(names)} methods "
                     f"({data['grid']} grid)"))
    report.provenance(data)
