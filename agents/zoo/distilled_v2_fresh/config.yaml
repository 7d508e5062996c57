algo: distill
env_id: LocoTraction-v4
distill:
  base: wear_pi_retuned
  suite: v2
  tuning: v2
  alpha: 0.5
  families: all
  episodes_per_family: 8
  rounds: 5
  fresh_episodes: true
  epochs: 20
  batch_size: 8192
  learning_rate: 0.001
  hidden:
  - 64
  - 64
seed: 0
hyperparams_file: agents/distill_v2_fresh.yml
