#!/usr/bin/env bash
# Train the paper's two presets with PPO, seeds 0-2, 2M steps each.
# Idempotent and parallel-safe: each run is guarded by a lock (flock), a run folder
# that exists is resumed from its newest checkpoint (a finished one returns at once),
# so several copies can work through the grid side by side and any of them can be
# killed and restarted.
# Usage: nohup scripts/train_ppo_grid.sh [STEPS] [--reverse] > runs/grid.log 2>&1 &
set -u
cd "$(dirname "$0")/.."
steps=${1:-2000000}
order=(0 1 2)
[[ "${2:-}" == "--reverse" ]] && order=(2 1 0)
mkdir -p runs
for seed in "${order[@]}"; do
  for preset in proposed comparative; do
    out="runs/${preset}-ppo-s${seed}"
    if [[ -f "$out/config.toml" ]]; then
      cmd=(.venv/bin/planargait train --resume "$out" --steps "$steps")
    else
      cmd=(.venv/bin/planargait train --algo ppo --preset "$preset" --steps "$steps" --envs 8 --seed "$seed"
           --out "$out" --set checkpoint_every_s=300)
    fi
    flock -n "$out.lock" "${cmd[@]}" >> "$out.log" 2>&1
    echo "$(date -Is) $out exit $?"
  done
done
