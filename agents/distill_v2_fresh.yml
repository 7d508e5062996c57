# agents/distill_v2.yml with fresh training episodes every DAgger round and one round more (issue 41, row N of
# docs/training.md): each round rolls out the next episodes_per_family episodes of every family's training block
# (5 × 8 = 40 distinct episodes a family instead of the same 8 every round), the students' spread at part throttle
# (0.35–0.80 over the five distilled_v2 seeds) being the gap the PPO stage could not close.
#   python train.py --hyperparams agents/distill_v2_fresh.yml --seed S -o runs/distill_v2_fresh_sS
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
  learning_rate: 1.0e-3
  hidden: [64, 64]
