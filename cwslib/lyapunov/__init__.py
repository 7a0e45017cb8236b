"""Chapter 6: the pusher-block grasp system, its hybrid simulators and the SOS Lyapunov
certificate of Algorithm 3 (tri-linear alternation), with independent checks.

Modules: :mod:`~cwslib.lyapunov.model` (Eq. 6.1-6.17), :mod:`~cwslib.lyapunov.simulate`
(event-driven and time-stepping), :mod:`~cwslib.lyapunov.pybullet_model`,
:mod:`~cwslib.lyapunov.conditions` (Eq. 6.27-6.30 as polynomials),
:mod:`~cwslib.lyapunov.program` (one SDP of Algorithm 3), :mod:`~cwslib.lyapunov.alternation`,
:mod:`~cwslib.lyapunov.initial` (Eq. 6.35-6.36), :mod:`~cwslib.lyapunov.falsify`,
:mod:`~cwslib.lyapunov.checks`, :mod:`~cwslib.lyapunov.polynomials`,
:mod:`~cwslib.lyapunov.region` (the certified region, its seal), :mod:`~cwslib.lyapunov.seed`
(a V fitted to simulated runs).
"""

from cwslib.lyapunov.alternation import AlternationSettings, Variant, run_variant
from cwslib.lyapunov.model import Controller, PusherBlock, lqr_controller
from cwslib.lyapunov.program import Certificate, Options, solve_step

__all__ = ["AlternationSettings", "Controller", "PusherBlock", "lqr_controller", "Certificate",
           "Options", "Variant", "run_variant", "solve_step"]
