#!/usr/bin/env bash
# The main job on a fresh machine: install, then benchmark the shipped PPO policy against
# Theorem 1 under every condition; writes results/benchmark.{md,csv}, episodes.csv,
# time_plots.png, envelope.png and the paper's figures results/paper_scenario.png; then the
# tables over seeds (results/seeds/seeds.md, performance_profile.png) and of the PPO
# recipes (results/ppo_recipes.md) from the scores kept in results/, without training.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
.venv/bin/python -m training.plot_paper --out results/paper_scenario.png
.venv/bin/python -m training.benchmark --episodes "${EPISODES:-200}" --out results "$@"
.venv/bin/python -m training.seeds report
.venv/bin/python -m benchmarks.ppo_recipes report
