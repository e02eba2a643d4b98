"""Shared fixtures of the Python suite.

``SOFTPLAN_STRICT=1`` (set by ``.ci/run``) turns every "cannot run here" skip (Ray missing) into a
failure: CI must run everything; elsewhere those tests skip with a notice."""

import os
import pathlib

import pytest

import softplan

ROOT = pathlib.Path(__file__).resolve().parents[3]
STRICT = os.environ.get("SOFTPLAN_STRICT", "") not in ("", "0")


def missing(reason: str) -> None:
    """Skip (or, under SOFTPLAN_STRICT, fail) a test whose prerequisite is missing."""
    if STRICT:
        pytest.fail(f"{reason} (SOFTPLAN_STRICT is set: CI must run this test)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def arm() -> softplan.Robot:
    return softplan.Robot.default()


@pytest.fixture(scope="session")
def line_plan(arm):
    return softplan.plan(arm, "paper-line")
