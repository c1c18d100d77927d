"""Options shared by the test suite: the random seed and the number of beats per RTL bench."""

from __future__ import annotations

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("sampler")
    group.addoption("--sampler-seed", type=int, default=1,
                    help="seed of every random stimulus (printed in the header and failures)")
    group.addoption("--sampler-count", type=int, default=10_000,
                    help="random beats per RTL bench, corners come on top")
    group.addoption("--sampler-waves", action="store_true",
                    help="record waves (FST, or VCD without liblz4-dev) in each run folder")


def pytest_report_header(config: pytest.Config) -> str:
    return (f"sampler: seed {config.getoption('--sampler-seed')}, "
            f"{config.getoption('--sampler-count')} beats per RTL bench")


@pytest.fixture(scope="session")
def sampler_seed(request: pytest.FixtureRequest) -> int:
    return request.config.getoption("--sampler-seed")


@pytest.fixture(scope="session")
def sampler_waves(request: pytest.FixtureRequest) -> bool:
    return request.config.getoption("--sampler-waves")


@pytest.fixture(scope="session")
def sampler_count(request: pytest.FixtureRequest) -> int:
    return request.config.getoption("--sampler-count")


_FIGURES: list[str] = []


@pytest.fixture(scope="session")
def figures():
    """Measured figures a test reports beside its bound; printed at the end of the run."""
    return _FIGURES


def pytest_terminal_summary(terminalreporter) -> None:
    if _FIGURES:
        terminalreporter.section("measured figures (bound beside measurement)")
        for line in _FIGURES:
            terminalreporter.write_line(line)
