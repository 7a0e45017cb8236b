"""Timings of the chapter-3 building blocks, printed as a table (median of repeats).

``python benchmarks/cws.py [--repeats 5]``. Timings are measured here, never asserted in tests.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cwslib import cws_margin, sos_cws_margin_lower_bound, support_region
from cwslib.checks import support_region_lp
from cwslib.contact_sets import rectangle_contacts, rpy_to_rotation
from cwslib.contacts import Contact
from cwslib.geometry import gravity_wrench
from cwslib.wrench_set import contact_wrench_set


def scene(mu: float = 0.7) -> list[Contact]:
    """Feet on two tilted blocks and a bounded hand (the Fig. 3-5 set)."""
    out = rectangle_contacts([0, 0.12, 0.2], rpy_to_rotation(0, 0.26, 0), 0.1, 0.05, mu)
    out += rectangle_contacts([0.35, -0.12, 0.35], rpy_to_rotation(0, -0.26, 0), 0.1, 0.05, mu)
    return out + [Contact([0.6, 0.25, 1.1], [-1, 0, 0], mu, 4, 200.0)]


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    contacts = scene()
    feet = contacts[:8]
    com = np.array([0.2, 0.0, 1.0])
    w = -gravity_wrench(90.27, com)
    soc = [Contact(c.position, c.normal, c.mu, None) for c in feet]
    rows = [
        ("H-rep, 8 foot contacts (double description)",
         lambda: contact_wrench_set(feet, cache=False)),
        ("H-rep, 8 feet + bounded hand", lambda: contact_wrench_set(contacts, cache=False)),
        ("cws_margin, cached H-rep", lambda: cws_margin(contacts, w, com)),
        ("cws_margin bracket, 8 second-order cones (cached)", lambda: cws_margin(soc, w, com)),
        ("support_region (cdd, cached H-rep)", lambda: support_region(contacts, 90.27)),
        ("support_region_lp (HiGHS projection)", lambda: support_region_lp(contacts, 90.27)),
        ("SOS lower bound, Eq. (5.19), 1 SDP", lambda: sos_cws_margin_lower_bound(feet, w, com)),
    ]
    print(f"{'operation':<52} {'median (s)':>12}")
    print("-" * 65)
    for name, fn in rows:
        print(f"{name:<52} {median_time(fn, args.repeats):>12.4f}")


if __name__ == "__main__":
    main()
