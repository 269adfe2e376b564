# Table 1 of the paper, plus rsl-rl's settings the paper does not print.
learning_rate: 5.0e-4
gamma: 0.998
num_learning_epochs: 4
lam: 0.95
clip_param: 0.2
entropy_coef: 0.0
num_mini_batches: 4     # Table 1's "batch size 4"
schedule: adaptive      # rsl-rl's KL-adaptive learning rate: what Figure 3a plots
desired_kl: 0.01
value_loss_coef: 1.0
max_grad_norm: 1.0
use_clipped_value_loss: true
init_noise_std: 1.0
actor_hidden_dims: [256, 128, 64]
critic_hidden_dims: [256, 128, 64]
activation: elu
obs_normalization: true
mixed_precision: false  # bfloat16 matrix products in the update (docs/results.md measures it)
compile_mode: null      # torch.compile of actor and critic: default | max-autotune-no-cudagraphs
