# One stage per pipeline; `dvc repro` regenerates everything, `dvc repro -f` from scratch.
# Outputs are committed to git (cache: false) and persist, so a failed run never deletes
# earlier results (the pipelines write atomically themselves).
stages:
  cws:
    cmd: python -m experiments.cws
    deps:
      - cwslib
      - experiments/cws.py
      - experiments/config.py
      - experiments/io.py
      - experiments/plots/cws.py
    params:
      - conf/cws/config.yaml:
      - conf/cws/profile/full.yaml:
    outs:
      - results/cws/tables:
          cache: false
          persist: true
      - results/cws/figures:
          cache: false
          persist: true
    metrics:
      - results/cws/metrics.json:
          cache: false
          persist: true
  walking:
    cmd: python -m experiments.walking
    deps:
      - cwslib
      - experiments/walking.py
      - experiments/config.py
      - experiments/io.py
      - experiments/plots/walking.py
      - experiments/plots/common.py
    params:
      - conf/walking/config.yaml:
      - conf/walking/profile/full.yaml:
    outs:
      - results/walking/tables:
          cache: false
          persist: true
      - results/walking/figures:
          cache: false
          persist: true
    metrics:
      - results/walking/metrics.json:
          cache: false
          persist: true
  compare:
    cmd: python -m experiments.compare
    deps:
      - experiments/compare.py
      - conf/reference/thesis.yaml
      - results/cws/metrics.json
      - results/walking/metrics.json
    outs:
      - results/summary.md:
          cache: false
          persist: true
      - results/summary.csv:
          cache: false
          persist: true
