"""The front's sign-off (stats/signoff.py): its picks come from the recorded measurements, and
a sampler that emits an impossible sample, a biased component or a wrong distribution is not
signed off."""

from __future__ import annotations

from collections import Counter

import pytest

from sampler_uvm.flow import compiled_model
from sampler_uvm.stats import signoff, sweep

REQUESTS = 1 << 16
CONFIG = next(c for c in sweep.CONFIGS if c.name == "lut12_interp1_nr3")


def test_the_picks_are_the_advisors_most_named_and_the_most_accurate_under_budget():
    table = sweep.load_table()
    picks = list(signoff.front_picks(table).values())
    named = Counter(a["advised"] for a in table["advice"].values() if a.get("advised"))
    assert picks[0] == named.most_common(1)[0][0]
    rows = {r["config"]: r for r in sweep.rows(table)}
    under = [r for r in rows.values() if r["DSP48E1"] is not None
             and r["bias_worst"] is not None and r["DSP48E1"] < signoff.DSP_BUDGET
             and r["impossible"] == 0]
    assert rows[picks[1]]["impossible"] == 0
    assert rows[picks[1]]["DSP48E1"] < signoff.DSP_BUDGET
    assert rows[picks[1]]["bias_worst"] == min(r["bias_worst"] for r in under)


def test_the_design_passes_the_cell_the_mistakes_below_fail():
    """At 2^16 requests the bias' 99% interval (8e-7 here) is under what biased_x moves."""
    cell = signoff.measure_cell(CONFIG, 0.3, 60.0, REQUESTS, seed=1)
    assert cell.passes(signoff.threshold()), cell


@pytest.mark.parametrize("mistake, fails", [
    ("behind_view", lambda c: c.impossible > 0),
    ("biased_x", lambda c: c.bias_reach > signoff.BIAS_TARGET),
    ("mirrored_azimuth", lambda c: c.p_value < signoff.threshold() or c.zero_cell_hits > 0),
])
def test_a_wrong_sampler_is_not_signed_off(mistake, fails, monkeypatch):
    sample = compiled_model.sample

    def wrong(*args, **kwargs):
        h, error = sample(*args, **kwargs)
        h = h.copy()
        if mistake == "behind_view":
            h[::1000] = -h[::1000]  # one sample in a thousand through the surface
        elif mistake == "biased_x":
            h[:, 0] += 1 << 13  # 3.8e-6 on every sample's x
        else:
            h[:, 1] = -h[:, 1]  # the view's plane mirrored: azimuth wrong off the view's axis
        return h, error

    monkeypatch.setattr(signoff.compiled_model, "sample", wrong)
    cell = signoff.measure_cell(CONFIG, 0.3, 60.0, REQUESTS, seed=1)
    assert fails(cell), f"{mistake} signed off: {cell}"
    assert not cell.passes(signoff.threshold())


def test_a_bad_request_count_is_exit_2(capsys):
    with pytest.raises(SystemExit) as stop:
        signoff.main(["--requests", "-1"])
    assert stop.value.code == 2
    assert "--requests" in capsys.readouterr().err


def test_a_guarded_configuration_is_taken_by_its_name():
    """--configs NAME_guard signs off NAME with the visible guard."""
    guarded = signoff.configurations()["lut12_interp1_nr2_cap25_guard"]
    assert guarded.visible_guard and guarded.cap_width == 25 and guarded.nr_iters == 2
    assert not signoff.configurations()["lut12_interp1_nr2_cap25"].visible_guard
