site_name: tether-env
site_description: A tether-deployment model of two projectiles joined by a braked reel, as a Gymnasium environment for learned reel control.
copyright: Copyright &copy; 2026 the tether-env authors, MIT license
strict: true

theme:
  name: material
  features:
    - content.code.copy
    - navigation.footer

# docs/env.md is filled in from the module docstring of tether_env.env
hooks:
  - docs/hooks.py

# tables written by the study commands (agents.robustness, .oracle, .report, .bead_count) beside their data,
# included in the pages that discuss them
exclude_docs: |
  hooks.py
  robustness/summary.md
  oracle_smoke/oracle.md
  oracle/oracle.md
  report/report.md
  convergence/convergence_*.md
  studies/rate_25beads.md
  studies/force_5ms.md
  studies/residual_25beads.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:      # results.md includes the study's own summary.md: one copy
      base_path: [docs]
      check_paths: true

nav:
  - Home: index.md
  - The environment: env.md
  - Training: training.md
  - Results: results.md
  - The oracle: oracle.md
  - The report: report.md
  - The fixed laws: baselines.md
  - The model: model.md
  - Parameters: parameters.md
  - The reproduction: reproduction.md
  - Validation: validation.md
  - Convergence in the bead count: convergence.md
  - Speed: speed.md
  - What was tried before v1: history.md
