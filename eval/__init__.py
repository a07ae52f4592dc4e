"""hoi evaluation: runs scenario files through hoi-preprocess and hoi-retarget and writes
eval/<scenario>/ (report.md, metrics.json, plots, key frames); run it through scripts/eval.sh
(or `python3 -m eval` from the repository root). docs/evaluation.md describes it.

Modules: common (paths, tools, the methods compared), readers (files the hoi tools write),
metrics (seated phase, seat placement, derived figures), scenarios (one scenario end to end),
plots, report (Markdown), groundtruth (a retargeted sit against a real one), cli (the entry).

Everything measured is computed by hoi-preprocess / hoi-retarget on this run (metrics JSON,
per-frame CSV, joint positions) or by this package from those files; nothing is hard-coded.
Python 3 with Debian's python3-numpy, python3-yaml and python3-matplotlib only.
"""
