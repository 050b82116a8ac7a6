#!/usr/bin/env bash
# The report on the sealed test set and the robustness sweeps, remade from the kept runs in runs/
# (docs/report.md, docs/results.md). Every seed of each controller flies; nothing is chosen here.
# Usage: bash scripts/make_report.sh [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${1:-2}"
controllers="residual=runs/residual_600k,residual_300k=runs/residual_study14,residual_privileged=runs/residual_privileged"
controllers+=",residual_scheduled=runs/residual_scheduled,residual_scheduled_slew=slew:0.02:runs/residual_scheduled"
controllers+=",residual_scheduled_slew_loop=runs/residual_scheduled_slew_loop_600k"
controllers+=",residual_scheduled_slew_loop_300k=runs/residual_scheduled_slew_loop"
controllers+=",rate=runs/rate_lin_1m,rate_constant=runs/rate_study30_1m,rate_600k=runs/rate_study30_600k,force=runs/force_lin_1m,force_constant=runs/force_100ms"
python -m agents.report --controllers "$controllers" --scenarios test --jobs "$jobs" --out docs/report
laws="none,lrm:distribution,llm:distribution,taper:distribution,llm:design_point,taper:design_point,taper:scheduled"
python -m agents.robustness --scenarios test --first 50 --jobs "$jobs" --out docs/robustness \
  --policies "$laws,$controllers"
