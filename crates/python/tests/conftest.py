"""Shared fixtures of the Python suite.

``SOFTPLAN_STRICT=1`` (set by ``.ci/run``) turns every "cannot run here" skip (Ray missing, the
CLI binary missing) into a failure: CI must run everything; elsewhere those tests skip with a
notice."""

import os
import pathlib
import shutil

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


@pytest.fixture(scope="session")
def cli() -> str:
    """The `softplan` binary: $SOFTPLAN_CLI, else target/release/softplan of this checkout."""
    p = os.environ.get("SOFTPLAN_CLI") or str(ROOT / "target" / "release" / "softplan")
    if not os.path.exists(p):
        p = shutil.which("softplan") or ""
    if not p:
        missing("the softplan CLI is not built (cargo build --release -p softplan-cli)")
    return p
