# The traction–wear trade-off of the learned controller: the default agent (agents/ppo.yml)
# trained at five reward weights on rail wear (LocoTraction-v0's wear_weight; default 0.2).
# python -m agents.sweep agents/sweeps/wear_weight.yaml --output docs/sweeps
name: wear_weight
hyperparams: agents/ppo.yml
timesteps: 1_000_000       # env steps per trial (the default agent trains 3 M)
n_envs: 64
eval_envs: 16
report_every: 250_000
cpus_per_trial: 1
max_failures: 2
grid:
  env_kwargs.wear_weight: [0.05, 0.1, 0.2, 0.4, 0.8]
