"""The framework installs like a package: `pip install .` (not editable) writes a tree that holds
every file the checkout's packages and data folders hold, and the environment regression runs
from that tree with the working directory outside the checkout."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# what a copy of the checkout leaves out: build products, caches, the history
NOT_SOURCE = shutil.ignore_patterns("build", ".git", ".nox", "*.egg-info", "__pycache__",
                                    ".pytest_cache", ".mypy_cache", ".ruff_cache")
CASE = "SmokeTest-block-verilator-none-always"


def _package_folders() -> dict[str, Path]:
    """sampler_uvm.X -> its folder in the checkout, from pyproject's package-dir."""
    table = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    return {name: REPO / folder for name, folder in table["package-dir"].items()}


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The package installed, not editable, into a folder of its own (its dependencies are the
    test environment's: what is checked is what the package itself ships)."""
    root = tmp_path_factory.mktemp("install")
    source = root / "source"
    shutil.copytree(REPO, source, ignore=NOT_SOURCE)
    site = root / "site"
    completed = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps",
         "--target", str(site), str(source)], capture_output=True, text=True)
    assert completed.returncode == 0, (f"pip install . failed: {completed.stderr[-2000:]}; "
                                       f"reproduce: pip install --target DIR --no-deps .")
    return site


def _source_files(folder: Path) -> list[Path]:
    """The files of a package folder that are the project's: what git tracks there (a run's
    lock files and caches are not), or, outside a git checkout, every file but those."""
    listed = subprocess.run(["git", "ls-files", "-z", "--", "."], cwd=folder,
                            capture_output=True, text=True)
    if listed.returncode == 0 and listed.stdout:
        return [folder / name for name in listed.stdout.split("\0") if name]
    return [path for path in folder.rglob("*") if path.is_file()
            and "__pycache__" not in path.parts and path.suffix not in (".pyc", ".lock")]


def test_the_installed_tree_holds_every_file_of_the_packages(installed: Path):
    missing = []
    for name, folder in _package_folders().items():
        target = installed / Path(*name.split("."))
        for path in _source_files(folder):
            relative = path.relative_to(folder)
            if not (target / relative).is_file():
                missing.append(f"{folder.name}/{relative}")
    assert not missing, (f"{len(missing)} file(s) of the checkout not installed by pip install . "
                         f"(pyproject package-data): {missing[:20]}")


@pytest.mark.rtl
def test_the_regression_runs_from_the_installed_tree_outside_the_checkout(installed: Path,
                                                                          tmp_path: Path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": str(installed),
           "SAMPLER_BUILD_ROOT": str(elsewhere / "build")}
    where = subprocess.run(
        [sys.executable, "-c", "import sampler_uvm.flow.toolchain as t; print(t.RTL_DIR)"],
        cwd=elsewhere, env=env, capture_output=True, text=True)
    assert Path(where.stdout.strip()).is_relative_to(installed), (
        f"sampler_uvm imported from {where.stdout.strip() or where.stderr[-500:]}, expected the "
        f"installed tree {installed}")
    command = [sys.executable, "-m", "sampler_uvm.env.regression", "--cases", CASE,
               "--simulators", "verilator", "--seeds", "1", "--workers", "1",
               "--out", str(elsewhere / "regression")]
    completed = subprocess.run(command, cwd=elsewhere, env=env, capture_output=True, text=True,
                               timeout=1200)
    assert completed.returncode == 0, (
        f"the regression from the installed tree exited {completed.returncode}: "
        f"{(completed.stdout + completed.stderr)[-3000:]}; reproduce: PYTHONPATH={installed} "
        f"{' '.join(command)} (from {elsewhere})")
    assert (elsewhere / "regression" / "regression.json").is_file()
