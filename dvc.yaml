# One stage per pipeline; `dvc repro` regenerates everything, `dvc repro -f` from scratch.
# Outputs are committed to git (cache: false) and persist, so a failed run never deletes
# earlier results (the pipelines write atomically themselves).
# deps: the whole library, plus every experiments module the stage's command imports
# (tests/test_dvc_deps.py fails when one is missing).
stages:
  cws:
    cmd: python -m experiments.cws
    deps:
      - cwslib
      - experiments/__init__.py
      - experiments/cws.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/plots/__init__.py
      - experiments/plots/cws.py
      - experiments/plots/common.py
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
      - experiments/__init__.py
      - experiments/walking.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/plots/__init__.py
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
  grasp_scaling:
    # Fig. 5-9 to 5-11: two Hydra multiruns (joblib launcher; hydra/launcher=submitit_slurm on
    # a cluster), one job per (contacts, facets, seed) point, grids in conf/grasp_scaling/sweep.
    # Sweep jobs write into their own multirun folder unless asked: out_dir= asks for results/.
    cmd:
      - python -m experiments.grasp_scaling --multirun +sweep=contacts out_dir=results/grasp_scaling
      - python -m experiments.grasp_scaling --multirun +sweep=facets out_dir=results/grasp_scaling
    deps:
      - cwslib
      - experiments/__init__.py
      - experiments/grasp_scaling.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
    params:
      - conf/grasp_scaling/config.yaml:
      - conf/grasp_scaling/sweep/contacts.yaml:
      - conf/grasp_scaling/sweep/facets.yaml:
    outs:
      - results/grasp_scaling:
          cache: false
          persist: true
  grasp:
    cmd: python -m experiments.grasp
    deps:
      - cwslib
      - experiments/__init__.py
      - experiments/grasp.py
      - experiments/grasp_scaling.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/plots/__init__.py
      - experiments/plots/grasp.py
      - experiments/plots/common.py
      - conf/grasp_scaling/sweep   # the grids collected (experiments.grasp_scaling.sweep_grid)
      - results/grasp_scaling
    params:
      - conf/grasp/config.yaml:
      - conf/grasp/profile/full.yaml:
    outs:
      - results/grasp/tables:
          cache: false
          persist: true
      - results/grasp/figures:
          cache: false
          persist: true
    metrics:
      - results/grasp/metrics.json:
          cache: false
          persist: true
  posture:
    cmd: python -m experiments.posture
    deps:
      - cwslib
      - experiments/__init__.py
      - experiments/posture.py
      - experiments/posture_config.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/plots/__init__.py
      - experiments/plots/posture.py
      - experiments/plots/common.py
    params:
      - conf/posture/config.yaml:
      - conf/posture/profile/full.yaml:
      - conf/posture/robot/talos.yaml:
      - conf/posture/robot/solo12.yaml:
      - conf/posture/terrain/table.yaml:
      - conf/posture/terrain/stones.yaml:
    outs:
      - results/posture/tables:
          cache: false
          persist: true
      - results/posture/figures:
          cache: false
          persist: true
    metrics:
      - results/posture/metrics.json:
          cache: false
          persist: true
  compare:
    cmd: python -m experiments.compare
    deps:
      - experiments/__init__.py
      - experiments/claims.py
      - experiments/compare.py
      - experiments/io.py
      - conf/reference/thesis.yaml
      - results/cws/metrics.json
      - results/walking/metrics.json
      - results/grasp/metrics.json
      - results/posture/metrics.json
    outs:
      - results/summary.md:
          cache: false
          persist: true
      - results/summary.csv:
          cache: false
          persist: true
