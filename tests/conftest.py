from __future__ import annotations

import pytest
import torch

from gait_sweep.bench import compose_config


@pytest.fixture(autouse=True, scope="session")
def _torch_threads():
    torch.set_num_threads(2)


@pytest.fixture
def compose():
    """Compose the project's Hydra config with overrides into typed objects."""
    return compose_config
