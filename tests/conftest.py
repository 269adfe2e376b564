from __future__ import annotations

import os

import pytest
import torch

from gait_sweep.config import compose_config


@pytest.fixture(autouse=True, scope="session")
def _torch_threads():
    torch.set_num_threads(2)


@pytest.fixture(autouse=True, scope="session")
def _out_of_tree_cwd(tmp_path_factory):
    """Run the suite from a temporary directory: MuJoCo writes MUJOCO_LOG.TXT into the working
    directory on every instability warning (tests provoke some), and subprocesses started without a
    cwd inherit this one, so the suite leaves nothing in the repository."""
    old = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("cwd"))
    yield
    os.chdir(old)


@pytest.fixture
def compose():
    """Compose the project's Hydra config with overrides into typed objects."""
    return compose_config
