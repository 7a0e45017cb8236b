# One stage per pipeline; `dvc repro` regenerates everything, `dvc repro -f` from scratch.
# Outputs are committed to git (cache: false) and persist, so a failed run never deletes
# earlier results (the pipelines write atomically themselves).
# deps: the whole library, plus every experiments module the stage's command imports
# (tests/test_dvc_deps.py fails when one is missing).
stages:
  cws:
    cmd: python -m experiments.cws
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/checks.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/cws.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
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
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/margin.py
      - cwslib/planning
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/walking.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/walking.py
      - experiments/plots/walking_scene.py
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
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/bmi
      - cwslib/contact_geometry.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/grasp
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/grasp_scaling.py
      - experiments/grasp_common.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
    params:
      - conf/grasp_scaling/config.yaml:
      - conf/grasp_scaling/sweep/contacts.yaml:
      - conf/grasp_scaling/sweep/facets.yaml:
    outs:
      - results/grasp_scaling:
          cache: false
          persist: true
  grasp_seeds:
    # Issue 20: the grasp pipeline's sequential-SDP cases from 5 starts each, one Hydra job per
    # (case, seed) (joblib here, hydra/launcher=submitit_slurm on a cluster); grid in
    # conf/grasp/sweep/seeds.yaml, settings those of the grasp pipeline (conf/grasp).
    cmd: python -m experiments.grasp_seeds --multirun +sweep=seeds out_dir=results/grasp_seeds
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/bmi
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/grasp
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/grasp_seeds.py
      - experiments/grasp_seeds_metrics.py
      - experiments/grasp.py
      - experiments/parallel.py
      - experiments/grasp_scaling_metrics.py
      - experiments/trends.py
      - experiments/grasp_common.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/grasp.py
      - experiments/plots/common.py
    params:
      - conf/grasp/config.yaml:
      - conf/grasp/profile/full.yaml:
      - conf/grasp/sweep/seeds.yaml:
    outs:
      - results/grasp_seeds:
          cache: false
          persist: true
  grasp:
    cmd: python -m experiments.grasp
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/bmi
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/grasp
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/grasp.py
      - experiments/parallel.py
      - experiments/grasp_scaling_metrics.py
      - experiments/grasp_seeds_metrics.py
      - experiments/trends.py
      - experiments/grasp_scaling.py
      - experiments/grasp_common.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/grasp.py
      - experiments/plots/common.py
      - conf/grasp_scaling/sweep   # the grids collected (experiments.grasp_scaling.sweep_grid)
      - conf/grasp/sweep/seeds.yaml   # the per-seed grid collected (grasp_seeds_metrics.seed_grid)
      - results/grasp_scaling
      - results/grasp_seeds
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
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/sim
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/posture.py
      - experiments/posture_config.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/posture_scene.py
      - experiments/plots/render.py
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
  grasp_reachability:
    # Fig. 5-12/5-13: a Hydra multirun of shards (joblib; hydra/launcher=submitit_slurm on a
    # cluster) writing outputs/grasp_reachability_shards, then the collecting run.
    cmd:
      - python -m experiments.grasp_reachability --multirun
      - python -m experiments.grasp_reachability
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/bmi
      - cwslib/contact_geometry.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/ik
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/grasp_reachability.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/grasp_reachability.py
      - experiments/plots/common.py
    params:
      - conf/grasp_reachability/config.yaml:
      - conf/grasp_reachability/profile/full.yaml:
      - conf/grasp_reachability/robot/ur5.yaml:
    outs:
      - results/grasp_reachability/tables:
          cache: false
          persist: true
      - results/grasp_reachability/figures:
          cache: false
          persist: true
    metrics:
      - results/grasp_reachability/metrics.json:
          cache: false
          persist: true
  grasp_arm_seeds:
    # Issue 20: the arm grasp from seeds 1-4 (Hydra multirun, joblib here,
    # hydra/launcher=submitit_slurm on a cluster), each the whole pipeline into s<seed>/;
    # the grasp_arm stage (seed 0) collects them.
    cmd: python -m experiments.grasp_arm --multirun +sweep=seeds out_dir=results/grasp_arm_seeds
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/bmi
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/grasp
      - cwslib/grasp_arm
      - cwslib/ik
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/sim
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/grasp_arm.py
      - experiments/grasp_arm_seeds.py
      - experiments/grasp_seeds_metrics.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/grasp_arm.py
      - experiments/plots/common.py
      - experiments/plots/mesh_panels.py
      - experiments/plots/posture_scene.py
      - experiments/plots/render.py
      - experiments/scenes/__init__.py
      - experiments/scenes/common.py
      - experiments/scenes/grasp_arm.py
    params:
      - conf/grasp_arm/config.yaml:
      - conf/grasp_arm/profile/full.yaml:
      - conf/grasp_arm/sweep/seeds.yaml:
    outs:
      - results/grasp_arm_seeds:
          cache: false
          persist: true
  grasp_arm:
    # Fig. 5-21 to 5-23: UR5 + Allegro grasp of a cylinder, Algorithm 1 with the kinematic BMI.
    cmd: python -m experiments.grasp_arm
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/bmi
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/grasp
      - cwslib/grasp_arm
      - cwslib/ik
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/sim
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/grasp_arm.py
      - experiments/grasp_arm_seeds.py
      - experiments/grasp_seeds_metrics.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/grasp_arm.py
      - experiments/plots/common.py
      - experiments/plots/mesh_panels.py
      - experiments/plots/posture_scene.py
      - experiments/plots/render.py
      - experiments/scenes/__init__.py
      - experiments/scenes/common.py
      - experiments/scenes/grasp_arm.py
      - conf/grasp_arm/sweep/seeds.yaml   # the per-seed grid collected (arm_seed_grid)
      - results/grasp_arm_seeds
    params:
      - conf/grasp_arm/config.yaml:
      - conf/grasp_arm/profile/full.yaml:
    outs:
      - results/grasp_arm/tables:
          cache: false
          persist: true
      - results/grasp_arm/figures:
          cache: false
          persist: true
    metrics:
      - results/grasp_arm/metrics.json:
          cache: false
          persist: true
  walls:
    cmd: python -m experiments.walls
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/sim
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/walls
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/walls.py
      - experiments/walls_tables.py
      - experiments/walls_dynamic.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/walls.py
      - experiments/plots/common.py
      - experiments/plots/mesh_panels.py
      - experiments/plots/posture_scene.py
      - experiments/plots/render.py
      - experiments/scenes/__init__.py
      - experiments/scenes/common.py
      - experiments/scenes/walls.py
    params:
      - conf/walls/config.yaml:
      - conf/walls/profile/full.yaml:
      - conf/walls/robot/talos.yaml:
    outs:
      - results/walls/tables:
          cache: false
          persist: true
      - results/walls/figures:
          cache: false
          persist: true
    metrics:
      - results/walls/metrics.json:
          cache: false
          persist: true
  lyapunov:
    cmd: python -m experiments.lyapunov
    deps:
      - cwslib/__init__.py
      - cwslib/lazy.py
      - cwslib/contact_geometry.py
      - cwslib/contact_sets.py
      - cwslib/contacts.py
      - cwslib/errors.py
      - cwslib/geometry.py
      - cwslib/lyapunov
      - cwslib/margin.py
      - cwslib/polygon.py
      - cwslib/polyhedron.py
      - cwslib/posture
      - cwslib/robots
      - cwslib/sim
      - cwslib/solvers.py
      - cwslib/sos.py
      - cwslib/sos_margin.py
      - cwslib/wrench_set.py
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/lyapunov.py
      - experiments/lyapunov_config.py
      - experiments/app.py
      - experiments/config.py
      - experiments/io.py
      - experiments/provenance.py
      - experiments/plots/__init__.py
      - experiments/plots/lyapunov.py
      - experiments/plots/common.py
      - conf/lyapunov
    outs:
      - results/lyapunov/tables:
          cache: false
          persist: true
      - results/lyapunov/figures:
          cache: false
          persist: true
    metrics:
      - results/lyapunov/metrics.json:
          cache: false
          persist: true
  compare:
    cmd: python -m experiments.compare
    deps:
      - cwslib/settings.py
      - experiments/__init__.py
      - experiments/claims.py
      - experiments/compare.py
      - experiments/io.py
      - experiments/provenance.py
      - conf/reference/thesis.yaml
      - results/cws/metrics.json
      - results/walking/metrics.json
      - results/grasp/metrics.json
      - results/posture/metrics.json
      - results/grasp_reachability/metrics.json
      - results/walls/metrics.json
      - results/grasp_arm/metrics.json
      - results/lyapunov/metrics.json
    outs:
      - results/summary.md:
          cache: false
          persist: true
      - results/summary.csv:
          cache: false
          persist: true
# Per-knot, per-iteration and sweep tables as DVC plots, so `dvc plots diff <rev>` compares
# runs. The HTML renderer loads vega from the internet; offline, use
# `dvc plots diff HEAD~1 --json` (or `dvc plots show --json`) or the PNG figures in
# results/*/figures, and `python -m experiments.compare --baseline HEAD~1` for the numbers.
plots:
  - lyapunov_trace_G_per_step:
      template: scatter
      title: "Algorithm 3: trace G_O per SDP (all variants)"
      x: iteration
      y:
        results/lyapunov/tables/alternation.csv: trace_G
  - walking_flat_margin_per_knot:
      template: linear
      title: "Flat ground: CWS margin (Eq. 4.8) per knot"
      x: t
      y:
        results/walking/tables/flat_cws_polytope.csv: margin
        results/walking/tables/flat_cws_ellipsoid.csv: margin
        results/walking/tables/flat_zmp.csv: margin
  - walking_terrain_margin_per_knot:
      template: linear
      title: "Cinderblocks: CWS margin (Eq. 4.8) per knot"
      x: t
      y:
        results/walking/tables/terrain_cws_polytope.csv: margin
        results/walking/tables/terrain_cws_ellipsoid.csv: margin
        results/walking/tables/terrain_zmp.csv: margin
  - grasp_epsilon_per_iteration:
      template: scatter
      title: "Grasp optimization: exact epsilon per iteration (all cases)"
      x: iteration
      y:
        results/grasp/tables/iterations.csv: exact_eps
  - grasp_scaling_time_per_sdp:
      template: scatter
      title: "Fig. 5-10/5-11 points: time per SDP"
      x: num_contacts
      y:
        results/grasp/tables/scaling.csv: time_per_sdp_s
  - grasp_scaling_sdp_calls:
      template: scatter
      title: "Fig. 5-9 points: SDP calls"
      x: num_contacts
      y:
        results/grasp/tables/scaling.csv: num_sdp
  - grasp_arm_epsilon_per_iteration:
      template: linear
      title: "Fig. 5-23: arm + hand grasp, exact epsilon per iteration"
      x: iteration
      y:
        results/grasp_arm/tables/iterations.csv: exact_eps
  - posture_push:
      template: scatter
      title: "Push test: failure force per direction"
      x: direction_deg
      y:
        results/posture/tables/push.csv: force_n
  - walls_margin_per_knot:
      template: linear
      title: "Walls (Sec. 5.5): exact CWS margin (Eq. 4.8) per knot, unoptimized vs optimized"
      x: knot
      y:
        results/walls/tables/knots_initial.csv: margin
        results/walls/tables/knots_optimized.csv: margin
  - walls_certified_per_knot:
      template: linear
      title: "Walls (Sec. 5.5): SOS-certified margin (Eq. 5.19) per knot"
      x: knot
      y:
        results/walls/tables/knots_optimized.csv: certified_eps
  - grasp_reachability_sdp_calls:
      template: scatter
      title: "Reachability (Fig. 5-13): SDP calls per target"
      x: target
      y:
        results/grasp_reachability/tables/targets.csv: sdp_calls
  - grasp_reachability_boundary_radius:
      template: scatter
      title: "Reachability: reach-boundary radius per direction"
      x: azimuth
      y:
        results/grasp_reachability/tables/boundary.csv: radius
