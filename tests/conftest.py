"""Shared fixtures: the default synthetic demonstrations and the skill learned from them."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill import demos, paper
from rcmskill.dmp import DMP
from rcmskill.skill import learn_skill


@pytest.fixture(scope="session")
def demonstrations() -> np.ndarray:
    return demos.synthesize(seed=0)


@pytest.fixture(scope="session")
def skill(demonstrations):
    return learn_skill(demonstrations, DMP(), goal=paper.default_goal(), seed=0)
