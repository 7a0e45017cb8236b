# @package _global_
# The same code path, smaller: the thesis, two variants, fewer samples and runs.
sos:
  iterations: 2
  bisect_iterations: 4
variants:
  - {name: vinit_region_jump_strict, init: v_init, products: true, region: 2.0, strict: 0.01,
     impact: jump, gain_trust: 0.2}
  - {name: inv_sealed_w25, init: v_feasible, products: true, region: 2.0, strict: 0.01,
     impact: jump, impact_level: false, region_shape: impact_invariant, w_scale: 25.0,
     ball_level: 1.05, ball_domains: true, seal_free: true}
verify:
  falsify_samples: 20000
  variant_samples: 5000
  sim_runs: 10
  sim_t_end: 2.0
  steps_runs: 1
  pybullet_runs: 3
  containment_samples: 10000
  fallback_variants: [vinit_region_jump_strict]
