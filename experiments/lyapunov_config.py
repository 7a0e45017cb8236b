"""Structured config of the ``lyapunov`` pipeline (``conf/lyapunov``), with range checks that
name the offending key (:class:`experiments.config.ConfigError`) before any solve.

The model (:class:`~cwslib.lyapunov.model.PusherBlock`), the variants
(:class:`~cwslib.lyapunov.alternation.Variant`) and Algorithm 3's loop
(:class:`~cwslib.lyapunov.alternation.AlternationSettings`) are the library's settings, with
their checks; the schema derives from them (:func:`experiments.config.schema_of`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore

from cwslib.lyapunov.alternation import AlternationSettings, Variant
from cwslib.lyapunov.model import PusherBlock
from experiments.config import Check, at_least, positive, schema_of

__all__ = ["ControllerConfig", "ChecksConfig", "LyapunovConfig"]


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
    model: PusherBlock = field(default_factory=PusherBlock)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    scale: list[float] = field(default_factory=lambda: [0.1, 0.1, 0.1, 4.0, 4.0, 1.0, 1.0,
                                                         1.0])
    sos: AlternationSettings = field(default_factory=AlternationSettings)
    thesis: Variant = field(default_factory=Variant)
    variants: list[Variant] = field(default_factory=list)
    verify: ChecksConfig = field(default_factory=ChecksConfig)

    def checks(self) -> list[Check]:
        names = [self.thesis.name] + [v.name for v in self.variants]
        return [
            ("scale", lambda: len(self.scale) == 8 and min(self.scale) > 0,
             "8 positive numbers (x = D z)"),
            ("variants", len(set(names)) == len(names), f"names must be distinct: {names}"),
            ("verify.fallback_variants", lambda: set(self.verify.fallback_variants) <= set(names),
             f"must name variants of this config ({', '.join(names)}); got "
             f"{[n for n in self.verify.fallback_variants if n not in names]}"),
        ]


ConfigStore.instance().store(name="lyapunov_schema", node=schema_of(LyapunovConfig))
