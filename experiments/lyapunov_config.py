"""Structured config of the ``lyapunov`` pipeline (``conf/lyapunov``), with range checks that
name the offending key (:class:`experiments.config.ConfigError`) before any solve."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore

from experiments.config import Check, at_least, positive

__all__ = ["ModelConfig", "ControllerConfig", "VariantConfig", "SOSConfig", "ChecksConfig",
           "LyapunovConfig"]

CONDITION_NAMES = ("slide+", "slide-", "impact1", "impact2")


@dataclass
class ModelConfig:
    """Eq. 6.1-6.9; only ``k`` is the thesis's, the rest are assumptions (conf comments)."""

    m: float = 1.0
    m1: float = 0.5
    m2: float = 0.5
    l: float = 0.05  # noqa: E741 - the thesis's name
    mu: float = 0.4
    g: float = 9.81
    k: float = 50.0

    def checks(self) -> list[Check]:
        return positive(self, "m", "m1", "m2", "l", "mu", "g", "k")


@dataclass
class ControllerConfig:
    """LQR weights per pusher and the force-feedback gain (Eq. 6.35-6.36)."""

    q_pos: float = 1.0e4
    q_vel: float = 1.0
    r: float = 1.0
    gamma: float = 0.5

    def checks(self) -> list[Check]:
        return positive(self, "q_pos", "q_vel", "r") + [
            ("gamma", 0 < self.gamma < 1, f"must lie in (0, 1) (Sec. 6.2.3), got {self.gamma}")]


@dataclass
class VariantConfig:
    """One formulation of the diagnostic table (see :class:`cwslib.lyapunov.Options`)."""

    name: str = "thesis"
    init: str = "lqr"
    degree: int = 2
    domains: bool = True
    products: bool = False
    strict: float = 0.0
    impact: str = "infinitesimal"
    impact_level: bool = True
    region: float | None = None
    level_multiplier: float = 1.0
    free_domain_multipliers: bool = False
    scaled: bool = True      # false: the SOS programs in the raw state (D = I)
    ball_level: float | None = None   # kappa: certify {V <= kappa rho} inside the region
    gain_trust: float | None = None   # trust region on K, b per step (relative)
    sublevel: float | None = None     # kappa: the region is {V <= kappa rho} (ROA form)
    inner_radius: float | None = None  # the scaled ball |z - z*| <= r inside {V <= kappa rho}
    upper_multiplier: float = 0.5     # the (kappa rho - V) multiplier fixed in v_init
    init_region: float | None = None  # sublevel variants: v_init on this ball instead
    ball_domains: bool = False        # ball_level on physical states (guards, sensors >= 0)
    ball_multiplier: float | None = None  # sigma_b fixed in v_init (null: level_multiplier)
    conditions: list[str] | None = None   # a subset of the four conditions (diagnostic only)
    solver: str = "CLARABEL"          # of every SDP of the variant (SCS: a second opinion)

    def checks(self) -> list[Check]:
        return [
            ("init", self.init in ("lqr", "v_init"), f"'lqr' or 'v_init', got {self.init}"),
            ("degree", self.degree in (2, 4), f"2 or 4, got {self.degree}"),
            ("impact", self.impact in ("infinitesimal", "jump"),
             f"'infinitesimal' or 'jump', got {self.impact}"),
            ("strict", self.strict >= 0, f"must be >= 0, got {self.strict}"),
            ("region", self.region is None or self.region > 0, "must be > 0 or null"),
            ("level_multiplier", self.level_multiplier > 0, "must be > 0"),
            ("gain_trust", self.gain_trust is None or self.gain_trust > 0, "> 0 or null"),
            ("ball_level", self.ball_level is None or (self.ball_level > 1
                                                       and self.region is not None),
             "must be > 1 and needs a region"),
            ("sublevel", self.sublevel is None or self.sublevel > 1, "must be > 1 or null"),
            ("inner_radius", self.inner_radius is None or (
                self.inner_radius > 0
                and (self.sublevel is not None or self.ball_level is not None)),
             "must be > 0 and needs a sublevel or a ball_level"),
            ("upper_multiplier", self.upper_multiplier > 0, "must be > 0"),
            ("solver", self.solver in ("CLARABEL", "SCS"), f"CLARABEL or SCS, got {self.solver}"),
            ("init_region", self.init_region is None or (self.init_region > 0
                                                         and self.sublevel is not None),
             "must be > 0 and needs a sublevel"),
            ("ball_multiplier", self.ball_multiplier is None or self.ball_multiplier > 0,
             "must be > 0 or null"),
            ("conditions", self.conditions is None or (
                len(self.conditions) > 0
                and set(self.conditions) <= {"slide+", "slide-", "impact1", "impact2"}),
             "a non-empty subset of slide+, slide-, impact1, impact2"),
        ]


@dataclass
class SOSConfig:
    """Algorithm 3 settings."""

    iterations: int = 5
    rel_tol: float = 1.0e-3
    rho_bounds: list[float] = field(default_factory=lambda: [1.0e-3, 1.0e4])
    bisect_iterations: int = 12
    second_solver: str = "SCS"

    def checks(self) -> list[Check]:
        return at_least(self, 1, "iterations", "bisect_iterations") + positive(
            self, "rel_tol") + [
            ("rho_bounds", lambda: len(self.rho_bounds) == 2
             and 0 < self.rho_bounds[0] < self.rho_bounds[1], "[lo, hi] with 0 < lo < hi")]


@dataclass
class ChecksConfig:
    """Independent checks (issue 14: >= 1e6 samples per mode, >= 200 runs)."""

    falsify_samples: int = 1_000_000
    variant_samples: int = 20_000
    sample_radius: float = 2.0
    sim_runs: int = 200
    sim_t_end: float = 3.0
    steps_runs: int = 3
    pybullet_runs: int = 200
    pybullet_dt: float = 1.0e-3
    containment_samples: int = 100_000
    tol: float = 1.0e-8
    G_backoff: float = 1.0e-5
    fallback_variants: list[str] = field(default_factory=list)

    def checks(self) -> list[Check]:
        return at_least(self, 1, "falsify_samples", "variant_samples", "sim_runs",
                        "containment_samples") + at_least(self, 0, "steps_runs",
                                                          "pybullet_runs") + positive(
            self, "sample_radius", "sim_t_end", "pybullet_dt", "tol") + [
            ("G_backoff", 0 <= self.G_backoff < 1, "must lie in [0, 1)")]


@dataclass
class LyapunovConfig:
    """``conf/lyapunov/config.yaml``."""

    out_dir: str = "results/lyapunov"
    seed: int = 0
    model: ModelConfig = field(default_factory=ModelConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    scale: list[float] = field(default_factory=lambda: [0.1, 0.1, 0.1, 4.0, 4.0, 1.0, 1.0,
                                                         1.0])
    sos: SOSConfig = field(default_factory=SOSConfig)
    thesis: VariantConfig = field(default_factory=VariantConfig)
    variants: list[VariantConfig] = field(default_factory=list)
    verify: ChecksConfig = field(default_factory=ChecksConfig)

    def checks(self) -> list[Check]:
        names = [self.thesis.name] + [v.name for v in self.variants]
        return [
            ("scale", lambda: len(self.scale) == 8 and min(self.scale) > 0,
             "8 positive numbers (x = D z)"),
            ("variants", len(set(names)) == len(names), f"names must be distinct: {names}"),
        ]


ConfigStore.instance().store(name="lyapunov_schema", node=LyapunovConfig)
