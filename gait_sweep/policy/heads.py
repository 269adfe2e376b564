"""The actor with one output layer per gait (ppo.actor_heads): a shared trunk, and the head of the gait
the observation's gait slot (env.gait_slots) names, so that gaits share what they can and each keeps
its own last layer.

The trunk is the hidden layers of ppo.actor_hidden_dims; each head is a linear layer on the trunk's
last features. The head is chosen from the slot columns of the normalised observation: a slot column
is positive exactly where its gait runs (a one-hot less its mean, over its std), so the choice needs
no input beside the observation and the exported policy keeps its one input. A gait without a slot
(all its columns negative) gets the mean of the heads. Everything else is rsl-rl's MLPModel.
"""

from __future__ import annotations

import torch
from rsl_rl.models import MLPModel
from rsl_rl.utils import resolve_nn_activation
from torch import nn

CLASS_NAME = "gait_sweep.policy.heads:HeadsModel"


class Heads(nn.Module):
    """trunk(x), then the head of x's gait slot: (N, input_dim) -> (N, output_dim)."""

    def __init__(self, input_dim: int, output_dim: int, hidden_dims: list[int], activation: str,
                 slot_columns: tuple[int, int]):
        super().__init__()
        layers: list[nn.Module] = []
        for width_in, width_out in zip([input_dim, *hidden_dims[:-1]], hidden_dims):
            layers += [nn.Linear(width_in, width_out), resolve_nn_activation(activation)]
        self.trunk = nn.Sequential(*layers)
        self.start, self.stop = slot_columns
        # every head's weights in one tensor (heads, features, output_dim), initialised as nn.Linear's; an
        # einsum, not a reshape of one wide layer, so the exported graph keeps its batch size free
        bound = hidden_dims[-1] ** -0.5
        self.head_weight = nn.Parameter(torch.empty(self.stop - self.start, hidden_dims[-1], output_dim).uniform_(-bound, bound))
        self.head_bias = nn.Parameter(torch.empty(self.stop - self.start, output_dim).uniform_(-bound, bound))

    def every_head(self, x: torch.Tensor) -> torch.Tensor:
        """(N, heads, output_dim): each head's output for every row."""
        return torch.einsum("nf,kfo->nko", self.trunk(x), self.head_weight) + self.head_bias

    def choice(self, x: torch.Tensor) -> torch.Tensor:
        """(N, heads): 1 for the head of each row's gait, 1/heads for each head where no slot is on."""
        on = (x[:, self.start:self.stop] > 0).to(x.dtype)
        none = on.sum(dim=-1, keepdim=True) == 0
        return torch.where(none, torch.full_like(on, 1.0 / on.shape[-1]), on)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (self.every_head(x) * self.choice(x).unsqueeze(-1)).sum(dim=1)


class HeadsModel(MLPModel):
    """rsl-rl's MLPModel whose MLP is Heads (the runner config's actor entry names this class)."""

    def __init__(self, obs, obs_groups: dict, obs_set: str, output_dim: int, hidden_dims=(256, 128, 64),
                 activation: str = "elu", obs_normalization: bool = False, distribution_cfg: dict | None = None,
                 slot_columns=(0, 1)):
        super().__init__(obs, obs_groups, obs_set, output_dim, hidden_dims, activation, obs_normalization,
                         distribution_cfg)
        width = self.distribution.input_dim if self.distribution is not None else output_dim
        self.mlp = Heads(self._get_latent_dim(), width, list(hidden_dims), activation, tuple(slot_columns))
        if self.distribution is not None:
            self.distribution.init_mlp_weights(self.mlp)
