# Chapter 6: force-feedback grasp controller with an SOS Lyapunov certificate (Eq. 6.1-6.36,
# Algorithm 3). Schema: experiments/lyapunov_config.py (LyapunovConfig), derived from the
# library's settings with their range checks: model = cwslib.lyapunov.PusherBlock, sos =
# AlternationSettings, thesis and variants = Variant (the Options of the SDPs + name, init,
# scaled; unset keys take the library defaults, e.g. conditions: all four).
# The thesis gives only the sensor gain k = 50 (20 ms); every other model and controller value
# below is an ASSUMPTION (no chapter-6 code is public).
defaults:
  - lyapunov_schema
  - _self_
  - profile: full        # after _self_: a profile overrides the values below

out_dir: results/lyapunov
seed: 0
model:
  m: 1.0        # assumption: block mass (kg)
  m1: 0.5       # assumption: pusher masses (kg)
  m2: 0.5
  l: 0.05       # assumption: block half-width (m)
  mu: 0.4       # assumption: table friction
  g: 9.81
  k: 50.0       # thesis: 20 ms sensor
controller:     # Eq. 6.35-6.36: LQR per pusher towards [-l, 0, l, 0] plus +-gamma zeta
  q_pos: 1.0e4  # assumption: LQR weights (kp = 100 N/m, closed loop ~14 rad/s)
  q_vel: 1.0
  r: 1.0
  gamma: 0.5    # assumption: thesis says strictly in (0, 1)
# state scaling x = D z for the SOS programs (m, m, m, N, N, m/s, m/s, m/s); V is reported in x
scale: [0.1, 0.1, 0.1, 4.0, 4.0, 1.0, 1.0, 1.0]
sos:
  iterations: 5
  rel_tol: 1.0e-3
  rho_bounds: [1.0e-3, 1.0e4]
  bisect_iterations: 12
  second_solver: SCS
# the formulation as written: V0 = LQR cost-to-go, S-procedure for V >= rho and the mode
# domains, the infinitesimal impact conditions (6.29-6.30), dV <= 0, unbounded state space
thesis:
  name: thesis
  init: lqr
# "make it work": each a switch of the diagnostic table (variants.csv)
variants:
  - {name: thesis_no_domains, init: lqr, domains: false}
  - {name: vinit_unbounded, init: v_init, products: true, strict: 0.01}
  - {name: vinit_region, init: v_init, products: true, region: 2.0}
  - {name: vinit_region_strict, init: v_init, products: true, region: 2.0, strict: 0.01}
  - {name: vinit_region_jump_strict, init: v_init, products: true, region: 2.0, strict: 0.01,
     impact: jump}
  - {name: vinit_region_jump_strict_freedom, init: v_init, products: true, region: 2.0,
     strict: 0.01, impact: jump, free_domain_multipliers: true}
  - {name: vinit_region_jump_strict_trust, init: v_init, products: true, region: 2.0,
     strict: 0.01, impact: jump, gain_trust: 0.2}
  - {name: vinit_region_jump_strict_sealed, init: v_init, products: true, region: 2.0,
     strict: 0.01, impact: jump, ball_level: 2.0}
  - {name: vinit_unscaled_region_jump_strict, init: v_init, products: true, region: 2.0,
     strict: 0.01, impact: jump, scaled: false}
  # region-sealed attempts (session 16). The ROA form: the conditions on {rho <= V <= kappa rho}
  # (S-procedure on kappa rho - V, no ball); v_init with constant multipliers, or from the
  # ball-region v_init with the multipliers then searched
  - {name: roa_sublevel, init: v_init, products: true, strict: 0.01, impact: jump,
     sublevel: 2.0, upper_multiplier: 0.1}
  - {name: roa_sublevel_from_region, init: v_init, products: true, strict: 0.01, impact: jump,
     sublevel: 1.5, init_region: 2.0, gain_trust: 0.2}
  # the ball region sealed on physical states only: {V <= 1.05 rho} n {phi, zeta >= 0} inside
  # the ball (sigma_b = 1 in v_init forces curvature >= 1, so a large fixed sigma_b)
  - {name: region_sealed_physical, init: v_init, products: true, region: 2.0, strict: 0.01,
     impact: jump, ball_level: 1.05, ball_domains: true, ball_multiplier: 300.0}
  - {name: region5_sealed_physical, init: v_init, products: true, region: 5.0, strict: 0.01,
     impact: jump, ball_level: 1.05, ball_domains: true, ball_multiplier: 3000.0}
  # the impact jump without the V >= rho multiplier (a fixed L_c = 1 there demands
  # V <= rho on the sphere at grazing impacts, against the seal), {V <= 1.5 rho} sealed and
  # holding the ball |z - z*| <= 0.2
  - {name: region_sealed_physical_impact_all, init: v_init, products: true, region: 2.0,
     strict: 0.01, impact: jump, impact_level: false, ball_level: 1.5, ball_domains: true,
     ball_multiplier: 100.0, inner_radius: 0.2}
  # which conditions the seal is incompatible with (diagnostics, never a certificate)
  - {name: sealed_slides_only, init: v_init, products: true, region: 2.0, strict: 0.01,
     impact: jump, ball_level: 1.05, ball_domains: true, ball_multiplier: 300.0,
     conditions: [slide+, slide-]}
  - {name: sealed_impacts_only, init: v_init, products: true, region: 2.0, strict: 0.01,
     impact: jump, ball_level: 1.05, ball_domains: true, ball_multiplier: 300.0,
     conditions: [impact1, impact2]}
  - {name: sealed_impacts_only_impact_all, init: v_init, products: true, region: 2.0,
     strict: 0.01, impact: jump, impact_level: false, ball_level: 1.05, ball_domains: true,
     ball_multiplier: 300.0, conditions: [impact1, impact2]}
  # issue 25, approach 1: the impact-invariant region (positions, w_i = zeta_i +- k m_i pd_i and
  # the kinetic energy: an impact maps it into itself). As before (v_init, constant level
  # multipliers): the jump's L (V - rho) term puts every sustained-contact state below rho
  - {name: inv_region, init: v_init, products: true, region: 2.0, strict: 0.01, impact: jump,
     region_shape: impact_invariant}
  # sealed in the linear form (V - 1.05 rho + t r - sum s_k h_k SOS, t free), V searched at
  # rho = 1 (v_feasible): with the jump's level multiplier; without it (impact_level: false:
  # V(x+) <= V(x-) on every impact in the region); the same in the ball; and with the w scale
  # D_w = k m1 D_v = 25 N (the sensor equivalent of the velocity scale) instead of D_zeta = 4 N
  - {name: inv_sealed_level, init: v_feasible, products: true, region: 2.0, strict: 0.01,
     impact: jump, region_shape: impact_invariant, ball_level: 1.05, ball_domains: true,
     seal_free: true}
  - {name: inv_sealed, init: v_feasible, products: true, region: 2.0, strict: 0.01,
     impact: jump, impact_level: false, region_shape: impact_invariant, ball_level: 1.05,
     ball_domains: true, seal_free: true}
  - {name: ball_sealed, init: v_feasible, products: true, region: 2.0, strict: 0.01,
     impact: jump, impact_level: false, ball_level: 1.05, ball_domains: true, seal_free: true}
  - {name: inv_sealed_w25, init: v_feasible, products: true, region: 2.0, strict: 0.01,
     impact: jump, impact_level: false, region_shape: impact_invariant, w_scale: 25.0,
     ball_level: 1.05, ball_domains: true, seal_free: true}
  # approach 4: log det G_O instead of the trace; V fitted to 60 runs of the LQR policy, then
  # rho by bisection with the region fixed (sim_fit)
  - {name: inv_sealed_w25_logdet, init: v_feasible, products: true, region: 2.0, strict: 0.01,
     impact: jump, impact_level: false, region_shape: impact_invariant, w_scale: 25.0,
     ball_level: 1.05, ball_domains: true, seal_free: true, objective: logdet}
  # the same with Clarabel's gap tolerance 1e-4 (feasibility 1e-7): the log-det SDPs stall with
  # residuals at 1e-8 and a gap near 1e-4 (optimal_inaccurate) otherwise
  - {name: inv_sealed_w25_logdet_gap, init: v_feasible, products: true, region: 2.0,
     strict: 0.01, impact: jump, impact_level: false, region_shape: impact_invariant,
     w_scale: 25.0, ball_level: 1.05, ball_domains: true, seal_free: true, objective: logdet,
     gap_tol: 1.0e-4}
  - {name: inv_sim_fit, init: sim_fit, products: true, region: 2.0, strict: 0.01,
     impact: jump, impact_level: false, region_shape: impact_invariant, w_scale: 25.0,
     ball_level: 1.05, ball_domains: true, seal_free: true}
verify:
  falsify_samples: 1000000   # issue 14: >= 1e6 per mode
  variant_samples: 20000     # per mode, for the diagnostic table
  sample_radius: 2.0         # scaled ball sampled for formulations without a region
  sim_runs: 200
  sim_t_end: 3.0
  steps_runs: 3
  pybullet_runs: 200
  pybullet_dt: 1.0e-3
  containment_samples: 100000
  tol: 1.0e-8
  G_backoff: 1.0e-5          # G_O scaled by 1 - this before the checks (solver tolerance)
  # when no variant passes the quick checks, the first of these with a certificate gets the
  # full checks (chosen before the run: the bounded-gain region variant)
  fallback_variants: [vinit_region_jump_strict_trust, vinit_region_jump_strict]

hydra:
  run:
    dir: outputs/lyapunov/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/lyapunov/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
