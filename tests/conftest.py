"""Shared fixtures: the firmware binding and the reference parameters of the tested
configuration (the default one unless IQP_TEST_CFG names another, e.g. "Q_COV=28")."""
from __future__ import annotations

import os

import pytest

from iqp.binding import Firmware, load
from reference.params import Params, params

CFG_PAIRS = tuple(p for p in os.environ.get("IQP_TEST_CFG", "").split() if p)


@pytest.fixture(scope="session")
def fw() -> Firmware:
    return load(list(CFG_PAIRS))


@pytest.fixture(scope="session")
def pq() -> Params:
    """Exact parameters with the firmware's quantized constants (differences are then the
    arithmetic's rounding only)."""
    return params(CFG_PAIRS, quantized=True)


@pytest.fixture(scope="session")
def pp() -> Params:
    """Exact physical parameters of ranges.toml."""
    return params(CFG_PAIRS)


@pytest.fixture(scope="session")
def fw_observe() -> Firmware:
    """The observe build of the same configuration: the host build with the value probes of
    firmware/include/observe.h."""
    return load(list(CFG_PAIRS), variant="observe")
