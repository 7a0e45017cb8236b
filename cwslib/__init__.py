"""cwslib: contact wrench sets, their margins and SOS certificates (H. Dai's thesis, ch. 3-5).

Wrenches are ``[force; torque about the world origin]`` in SI units; gravity is
``(0, 0, -9.81)``.
"""

from typing import TYPE_CHECKING

from cwslib.contacts import Contact, friction_cone_edges
from cwslib.errors import (
    CWSError,
    DegenerateWrenchSetError,
    EmptyContactSetError,
    SolverError,
    UnboundedRegionError,
)
from cwslib.geometry import GRAVITY, force_to_wrench, gravity_wrench, skew, wrench_transform
from cwslib.lazy import lazy_attributes

if TYPE_CHECKING:
    from cwslib.margin import (
        MarginBracket,
        cws_margin,
        cws_slice,
        support_region,
        support_region_margin,
    )
    from cwslib.sos_margin import SOSMarginCertificate, sos_cws_margin_lower_bound
    from cwslib.wrench_set import ContactWrenchSet, contact_wrench_set

#: Names imported on first use (their modules load cdd, scipy and cvxpy): ``import cwslib``,
#: and so ``import cwslib.sim``, stays light.
_LAZY = {
    "MarginBracket": "cwslib.margin",
    "cws_margin": "cwslib.margin",
    "cws_slice": "cwslib.margin",
    "support_region": "cwslib.margin",
    "support_region_margin": "cwslib.margin",
    "SOSMarginCertificate": "cwslib.sos_margin",
    "sos_cws_margin_lower_bound": "cwslib.sos_margin",
    "ContactWrenchSet": "cwslib.wrench_set",
    "contact_wrench_set": "cwslib.wrench_set",
}


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, globals())

__all__ = [
    "GRAVITY",
    "CWSError",
    "Contact",
    "ContactWrenchSet",
    "DegenerateWrenchSetError",
    "EmptyContactSetError",
    "MarginBracket",
    "SOSMarginCertificate",
    "SolverError",
    "UnboundedRegionError",
    "contact_wrench_set",
    "cws_margin",
    "cws_slice",
    "force_to_wrench",
    "friction_cone_edges",
    "gravity_wrench",
    "skew",
    "sos_cws_margin_lower_bound",
    "support_region",
    "support_region_margin",
    "wrench_transform",
]
