# Section 5.3: force-closure grasp synthesis and optimization.
# Schema and range checks: experiments/grasp.py (GraspConfig).
defaults:
  - grasp_schema
  - _self_
  - profile: full      # after _self_: a profile overrides the defaults below
  - override hydra/launcher: joblib   # the per-seed multirun (experiments.grasp_seeds)

out_dir: results/grasp
synthesis:
  num_contacts: 3       # sphere, ellipsoid, cylinder (the diamond takes 4)
  num_edges: 4          # linearized cones, unit-length edges (thesis code), mu = 1 (cylinder 2)
  seeds: [0, 1, 2]      # randomizations of the sequential SDP tried in turn
optimization:
  # Algorithm 1, linearized cones (Fig. 5-14 to 5-16): l0 from an l0-free certificate,
  # refreshed at stalls, warm-started step 2 (cwslib.grasp.alternation)
  alternation_iterations: 40
  soc_alternation_iterations: 60  # Algorithm 1, second-order cones (Fig. 5-17)
  soc_time_limit_s: 900.0         # a safety stop; the run ends by its iteration limit or patience
  # Second-order cones: step 2's lifted products grow with the objective weight, so the
  # linearized cases' trust radius 0.3 / weight 20 spent 8-30 SDPs per failed BMI (4 iterations,
  # 147 s, eps 0.540). Radius 0.1, weight 2, abandoning a BMI after 3 non-improving SDPs, and
  # re-fixing l0 whenever an iteration gains < 0.5 % (without: 0.681 after 40 iterations);
  # recertify: a step whose fixed-l0 bound misses but whose exact eps rose is certified with
  # l0 free (without: nothing accepted after 0.763, iteration 35; with: 0.836 at iteration 60).
  soc_trust_radius: 0.1
  soc_objective_weight: 2.0
  soc_stall_iterations: 3
  soc_rtol: 0.005
  soc_l0_refreshes: 100
  soc_recertify: true
  binary_search_steps: 12         # Algorithm 2 on the diamond (Fig. 5-18 to 5-20)
  # Algorithm 1 on the diamond from Algorithm 2's start, the thesis' step 2 as written (Sec. 5.3.4)
  diamond_alternation_iterations: 10
  diamond_alternation_time_limit_s: 400.0
  sphere_start: fc                # sphere_lin from a non-degenerate force-closure grasp
  extra_sphere_cases: true        # + sphere_lin_degenerate (synthesized start), sphere_lin_feasibility
  thesis_step2_case: true         # + sphere_lin_thesis: the thesis' step 2 as written, cold-started
  # Algorithm 2 on the diamond: joint (l2 = s l2_ref + m^T diag(d) m and contacts in one BMI),
  # each BMI warm-started at the incumbent, levels at most 1.3 x the incumbent's eps (the
  # upper end re-opened after each accepted level). From w = 0 and levels 2 x above, the joint
  # BMI did not converge (diamond 0.0117, 0.0098 from 0.0078; cube 0.308, 0.257, 0.231 from
  # 0.2055). The reduced variant (l2 held) stays an option: binary_search_variant=reduced.
  binary_search_variant: joint
  joint_multipliers: scaled_diagonal
  binary_search_warm_start: true
  binary_search_upper_factor: 1.3
  binary_search_regrow_upper: true
  binary_search_rtol: 0.002
  # Facet search (cwslib.grasp.facet_search): the warm-started BMI never leaves the incumbent's
  # facets (the admissible regions of Eq. 5.34-5.36 are disjoint), so when a level fails, the 2
  # best single-contact moves to an adjacent facet (by qhull) are certified / re-solved.
  binary_search_facet_candidates: 2
  best_grasp_starts: 2            # Nelder-Mead starts of the independent optimum search
scaling:
  enabled: true
  points_dir: results/grasp_scaling   # written by python -m experiments.grasp_scaling -m +sweep=...
  sweeps: [contacts, facets]
# Per-seed runs of the sequential-SDP cases (issue 20), grid in sweep/seeds.yaml:
#   python -m experiments.grasp_seeds --multirun +sweep=seeds out_dir=results/grasp_seeds
# seed 0 is the pipeline's own start; seeds >= 1 move each contact by perturbation x the
# object's size along a random tangent (force closure: other randomizations of Algorithm 4).
seeds:
  enabled: true
  points_dir: results/grasp_seeds
  case: polyhedron      # of one job
  seed: 0               # of one job
  perturbation: 0.05

hydra:
  run:
    dir: outputs/grasp/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/grasp/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
