"""The actor as a small mixture of experts (ppo.actor_experts > 1): one way of holding several gaits in one
network by structure, measured beside the plain MLP (docs/results/distill.md).

Each expert is an MLP of ppo.actor_hidden_dims; a gate (an MLP of ppo.actor_gate_hidden_dims) reads the
same normalised observation and blends the experts' outputs by its softmax, so the gait slot of the
observation can route each gait to its own experts without the policy being told which gait it runs
(the exported policy keeps its one input). Everything else is rsl-rl's MLPModel: the normaliser, the
action distribution, the ONNX export (which copies `mlp`, whatever module it is).
"""

from __future__ import annotations

import torch
from rsl_rl.models import MLPModel
from rsl_rl.modules import MLP
from torch import nn

CLASS_NAME = "gait_sweep.policy.mixture:MixtureModel"


class Mixture(nn.Module):
    """sum_k softmax(gate(x))_k expert_k(x), batched: (N, input_dim) -> (N, output_dim)."""

    def __init__(self, input_dim: int, output_dim: int, hidden_dims: list[int], activation: str, experts: int,
                 gate_hidden_dims: list[int]):
        super().__init__()
        self.experts = nn.ModuleList(MLP(input_dim, output_dim, hidden_dims, activation) for _ in range(experts))
        self.gate = MLP(input_dim, experts, gate_hidden_dims, activation)

    def weights(self, x: torch.Tensor) -> torch.Tensor:
        """(N, experts): each expert's share of the output."""
        return torch.softmax(self.gate(x), dim=-1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = torch.stack([expert(x) for expert in self.experts], dim=-1)  # (N, output_dim, experts)
        return (out * self.weights(x).unsqueeze(-2)).sum(dim=-1)


class MixtureModel(MLPModel):
    """rsl-rl's MLPModel whose MLP is a Mixture (the runner config's actor entry names this class)."""

    def __init__(self, obs, obs_groups: dict, obs_set: str, output_dim: int, hidden_dims=(256, 128, 64),
                 activation: str = "elu", obs_normalization: bool = False, distribution_cfg: dict | None = None,
                 experts: int = 2, gate_hidden_dims=(64,)):
        super().__init__(obs, obs_groups, obs_set, output_dim, hidden_dims, activation, obs_normalization,
                         distribution_cfg)
        width = self.distribution.input_dim if self.distribution is not None else output_dim
        self.mlp = Mixture(self._get_latent_dim(), width, list(hidden_dims), activation, experts,
                           list(gate_hidden_dims))
        if self.distribution is not None:
            self.distribution.init_mlp_weights(self.mlp)
