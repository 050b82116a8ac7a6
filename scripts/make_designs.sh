#!/usr/bin/env bash
# Every saved design of the package: each law at each named point of Figs. 11-18 and over the
# randomised distribution (see tether_env/design). Usage: bash scripts/make_designs.sh [points|distribution]
set -euo pipefail
which="${1:-all}"
out=tether_env/data/designs
points="design_point drop_speed_400 drop_speed_650 drop_speed_900 drag_ratio_1.25 drag_ratio_5 mass_ratio_0.005 mass_ratio_0.03"
if [[ "$which" == all || "$which" == points ]]; then
  for at in $points; do
    for law in llm lrm taper; do
      python -m tether_env.design --law "$law" --at "$at" --json "$out/${law}_${at}.json"
    done
  done
fi
if [[ "$which" == all || "$which" == distribution ]]; then
  for law in llm lrm taper; do
    python -m tether_env.design --law "$law" --at distribution --json "$out/${law}_distribution.json"
  done
fi
