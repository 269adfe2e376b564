from __future__ import annotations

import os

import pytest
import torch

from gait_sweep.config import GROUPS, compose_config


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


def named_source(overrides: list[str], file: str, message: str) -> str:
    """What a config error must name as its source: the command-line override that set the rejected
    field (the one the message starts with), else the group file the value came from."""
    field = message.split(":", 1)[0].split("[", 1)[0]
    for item in overrides:
        key = item.split("=", 1)[0].lstrip("+~")
        if key not in GROUPS and (field == key or field.startswith(key + ".")):
            return f"command-line override {item}"
    return file
