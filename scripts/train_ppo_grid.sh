#!/usr/bin/env bash
# Train the paper's two presets with PPO, seeds 0-2, 2M steps each, one run at a time.
# Idempotent: a run folder that exists is resumed from its newest checkpoint (a
# finished run returns at once), so the script can be restarted after any kill.
# Usage: nohup scripts/train_ppo_grid.sh [STEPS] > runs/grid.log 2>&1 &
set -u
cd "$(dirname "$0")/.."
steps=${1:-2000000}
for seed in 0 1 2; do
  for preset in proposed comparative; do
    out="runs/${preset}-ppo-s${seed}"
    if [[ -f "$out/config.toml" ]]; then
      .venv/bin/planargait train --resume "$out" --steps "$steps" >> "$out.log" 2>&1
    else
      .venv/bin/planargait train --algo ppo --preset "$preset" --steps "$steps" --envs 8 --seed "$seed" \
        --out "$out" --set checkpoint_every_s=300 >> "$out.log" 2>&1
    fi
    echo "$(date -Is) $out exit $?"
  done
done
