import numpy as np
import pytest

import ocqs


@pytest.fixture
def puma():
    return ocqs.examples.puma600()


def simple_task(**kw):
    base = dict(
        via_points=[[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]],
        velocity=[1.0, 2.0],
        acceleration=[2.0, 3.0],
        jerk=[5.0, 6.0],
    )
    base.update(kw)
    return ocqs.Task(**base)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
