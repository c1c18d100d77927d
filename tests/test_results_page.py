"""The results page and the README's figures are generated from measurements/, never typed:
both match what the generator writes from the committed data, and the README quotes no
measured figure outside its generated block."""

from __future__ import annotations

import re
import shutil

import pytest

from sampler_uvm.reports import results_page

pytestmark = pytest.mark.skipif(
    shutil.which("git") is None or not (results_page.REPOSITORY / ".git").exists(),
    reason="the page dates each figure by its commit: it needs the checkout's git history")

# a measured figure: a number followed by a unit this project measures in
MEASURED = re.compile(r"\b\d[\d,.]*\s*(MHz|ns\b|DSP48E1|MULT18X18D|LUT4?\b|RAMB18|DP16KD|FF\b|"
                      r"samples/s|cycles\b|spp\b|x the estimator)")


def test_the_results_page_is_what_the_measurements_say():
    page = results_page.PAGE.read_text()
    assert page == results_page.page(), (
        "docs/results.md differs from measurements/; regenerate: "
        "python -m sampler_uvm.reports.results_page")


def test_the_readme_quotes_only_generated_figures():
    text = results_page.README.read_text()
    assert text == results_page.readme_with_headline(text), (
        "the README's generated block differs from measurements/; regenerate: "
        "python -m sampler_uvm.reports.results_page")
    outside = re.sub(re.escape(results_page.BEGIN) + ".*?" + re.escape(results_page.END), "",
                     text, flags=re.S)
    typed = [m.group(0) for m in MEASURED.finditer(outside)]
    assert not typed, f"the README types measured figures outside its generated block: {typed}"
    hashes = [h for h in re.findall(r"\b[0-9a-f]{7,40}\b", outside)
              if re.search(r"\d", h) and re.search(r"[a-f]", h)]
    assert not hashes, f"the README names commits: {hashes}"


def test_the_generator_refuses_a_readme_without_its_block(tmp_path, monkeypatch, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# no generated block\n")
    monkeypatch.setattr(results_page, "README", readme)
    assert results_page.main(["--check"]) == 2
    assert "no generated block" in capsys.readouterr().err
