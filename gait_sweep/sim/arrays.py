"""Where a GaitEnv's per-env state lives, and the one namespace its stages compute in.

The mujoco backend keeps every per-env array in numpy on the host: mujoco.rollout reads and writes them
in place. The warp backend keeps them in torch tensors on the config's device, where MuJoCo Warp's
buffers are copied to and from them (gait_sweep.sim.physics) and the policy reads them, so that on a GPU a
policy step moves nothing through the host but what a decision there needs: which envs reset, and the
random draws for them.

The stages (geometry, eq. 23 energy, the reward terms, the aborts, the gait tracker, the observation
terms) are written once against the Python array API standard, through the namespace of their inputs,
and run unchanged on either kind of array: numpy itself for numpy arrays (numpy >= 2.1 implements the
standard's names, and a wrapper's few microseconds a call add up over a step's hundred calls when N is
small), array_api_compat's torch namespace for torch tensors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import array_api_compat
import numpy as np
import torch

Array = np.ndarray | torch.Tensor  # what the stages take and return: one kind per env, never mixed


def namespace(*arrays: Array):
    """The array API namespace of the stages' inputs (one kind per call)."""
    if isinstance(arrays[0], np.ndarray):
        return np
    return array_api_compat.array_namespace(*arrays)


@dataclass(frozen=True)
class Arrays:
    """A kind of array and its device: numpy on the host, or torch on a device."""

    xp: Any  # numpy, or array_api_compat's torch namespace
    device: Any  # "cpu" for numpy, a torch.device for torch

    @classmethod
    def host(cls) -> "Arrays":
        return cls(np, "cpu")

    @classmethod
    def torch_on(cls, device: str) -> "Arrays":
        import array_api_compat.torch

        return cls(array_api_compat.torch, torch.device(device))

    @property
    def is_torch(self) -> bool:
        return self.xp is not np

    def zeros(self, shape, dtype=None):
        return self.xp.zeros(shape, dtype=dtype or self.xp.float64, device=self.device)

    def asarray(self, x, dtype=None):
        """Host values (numpy, lists, scalars) as an array of this kind (a copy)."""
        if self.is_torch:
            return torch.from_numpy(np.array(x)).to(device=self.device, dtype=dtype)
        return np.array(x, dtype=dtype)

    def to_numpy(self, x) -> np.ndarray:
        """An array of this kind on the host (a view where it already is one)."""
        return x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x)

    def to_torch(self, x, device) -> torch.Tensor:
        """An array of this kind as a torch tensor on `device` (no copy where it is one already)."""
        return x.to(device) if isinstance(x, torch.Tensor) else torch.from_numpy(x).to(device)

    def copy(self, x):
        return x.clone() if self.is_torch else x.copy()
