"""Thesis claims (``conf/reference/thesis.yaml``) judged against the pipelines' metrics.

Every row of the reference file names a thesis claim, where its number comes from, the metric
of this workspace that tests it and the rule, fixed before the run. A row is one of three kinds:

``claim``
    something the thesis states (a figure, a sentence, a table); counted in the headline
    "N reproduced, M not reproduced, K not run, of T".
``check``
    an independent check of this workspace (e.g. the pybullet push test of a posture) that
    confirms or does not confirm a claim; listed apart, verdict ``confirmed`` /
    ``not confirmed``.
``timing``
    a solve time beside the thesis's (other hardware and solvers): a benchmark, never a
    reproduction; listed apart with both numbers.

A row whose pipeline has not been built, whose metric is missing or not finite is ``not run``,
never ``yes``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

__all__ = [
    "CHECKS",
    "KINDS",
    "load_claims",
    "judge",
    "rule_text",
    "our_value",
    "verdict",
    "load_metrics",
    "claims_table",
]

#: Rule names: ``le``/``ge`` against ``threshold``; ``rel``/``abs`` against ``thesis`` with
#: ``tol``; ``ge_rel``/``le_rel`` against ``factor * thesis``; ``between`` in ``[lo, hi]``;
#: ``interval_within``: a confidence interval (``metric`` its lower end, ``metric_high`` its
#: upper end) lies inside ``[lo, hi]`` — one row, one verdict, for a trend claim.
CHECKS = ("le", "ge", "rel", "abs", "ge_rel", "le_rel", "between", "interval_within")
KINDS = ("claim", "check", "timing")
_REQUIRED = ("id", "pipeline", "claim", "source", "value_source", "thesis", "check", "kind")
_RULE_KEYS = {
    "le": ("threshold",), "ge": ("threshold",), "rel": ("tol",), "abs": ("tol",),
    "ge_rel": ("factor",), "le_rel": ("factor",), "between": ("lo", "hi"),
    "interval_within": ("metric_high", "lo", "hi"),
}


def load_claims(reference: Path) -> list[dict[str, Any]]:
    """The claim rows of ``reference``, validated (a malformed row raises, naming it)."""
    rows = yaml.safe_load(Path(reference).read_text())["claims"]
    seen: set[str] = set()
    for i, row in enumerate(rows):
        name = row.get("id", f"row {i}")
        row.setdefault("kind", "claim")
        missing = [k for k in _REQUIRED if k not in row]
        if missing:
            raise ValueError(f"claim {name}: missing {', '.join(missing)}")
        if row["check"] not in CHECKS:
            raise ValueError(f"claim {name}: unknown check {row['check']!r} (one of {CHECKS})")
        if row["kind"] not in KINDS:
            raise ValueError(f"claim {name}: unknown kind {row['kind']!r} (one of {KINDS})")
        lacking = [k for k in _RULE_KEYS[row["check"]] if k not in row]
        if row["check"] in ("rel", "abs", "ge_rel", "le_rel") and row["thesis"] is None:
            lacking.append("a thesis value")
        if lacking:
            raise ValueError(f"claim {name}: check {row['check']} needs {', '.join(lacking)}")
        if name in seen:
            raise ValueError(f"claim {name}: duplicate id")
        seen.add(name)
    return rows


def judge(check: str, ours: float, claim: Mapping[str, Any]) -> bool:
    """Whether ``ours`` satisfies ``claim``'s rule ``check``."""
    thesis = math.nan if claim.get("thesis") is None else float(claim["thesis"])
    if check == "le":
        return ours <= claim["threshold"]
    if check == "ge":
        return ours >= claim["threshold"]
    if check == "rel":
        return abs(ours - thesis) <= claim["tol"] * abs(thesis)
    if check == "abs":
        return abs(ours - thesis) <= claim["tol"]
    if check == "ge_rel":
        return ours >= claim["factor"] * thesis
    if check == "le_rel":
        return ours <= claim["factor"] * thesis
    if check == "between":
        return claim["lo"] <= ours <= claim["hi"]
    raise ValueError(f"unknown check {check!r} in claim {claim.get('id')}")


def rule_text(claim: Mapping[str, Any]) -> str:
    """The rule as a reader sees it in the table (``<= 0.02``, ``>= 0.9 x thesis``, ...)."""
    check = claim["check"]
    if check in ("le", "ge"):
        return f"{'<=' if check == 'le' else '>='} {claim['threshold']:g}"
    if check in ("ge_rel", "le_rel"):
        return f"{'>=' if check == 'ge_rel' else '<='} {claim['factor']:g} x thesis"
    if check == "between":
        return f"in [{claim['lo']:g}, {claim['hi']:g}]"
    if check == "interval_within":
        return f"95 % CI inside [{claim['lo']:g}, {claim['hi']:g}]"
    return f"within {claim['tol']:g}{' (rel)' if check == 'rel' else ''}"


def _number(value: Any) -> float | None:
    if value is None or isinstance(value, str):
        return None
    value = float(value)
    return None if math.isnan(value) else value


def our_value(claim: Mapping[str, Any], metrics: Mapping[str, Any]) -> float | None:
    """The row's number: ``metric``, or ``metric / over`` or ``metric - minus`` when given;
    ``None`` when any of them is missing or not a finite number (or ``over`` is 0)."""
    ours = _number(metrics.get(claim["metric"])) if claim.get("metric") else None
    if ours is None:
        return None
    if "over" in claim:
        den = _number(metrics.get(claim["over"]))
        return None if den is None or den == 0 else ours / den
    if "minus" in claim:
        sub = _number(metrics.get(claim["minus"]))
        return None if sub is None else ours - sub
    return ours


def verdict(claim: Mapping[str, Any], metrics: Mapping[str, Any]) -> tuple[str, float | None]:
    """The row's verdict and our number.

    ``yes`` / ``no`` for claims, ``confirmed`` / ``not confirmed`` for checks, ``faster`` /
    ``slower`` for timings; ``not run`` when the metric is missing or not a finite number.
    """
    ours = our_value(claim, metrics)
    if ours is None:
        return "not run", ours
    if claim["check"] == "interval_within":
        high = _number(metrics.get(claim["metric_high"]))
        if high is None:
            return "not run", None
        ok = claim["lo"] <= ours and high <= claim["hi"]
    else:
        ok = judge(claim["check"], ours, claim)
    if claim["kind"] == "check":
        return ("confirmed" if ok else "not confirmed"), ours
    if claim["kind"] == "timing":
        return ("faster" if ok else "slower"), ours
    return ("yes" if ok else "no"), ours


def load_metrics(results: Path, pipeline: str) -> dict[str, Any]:
    """``results/<pipeline>/metrics.json`` ({} when the pipeline has not been run).

    Raises
    ------
    ValueError
        The file is not a JSON object (the message names the file).
    """
    path = Path(results) / pipeline / "metrics.json"
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a JSON object of metrics")
    return data


def claims_table(
    claims: list[dict[str, Any]], metrics_of: Mapping[str, Mapping[str, Any]]
) -> pd.DataFrame:
    """One row per claim: kind, thesis value and its source, ours, rule, verdict.

    Parameters
    ----------
    claims : list of dict
        From :func:`load_claims`.
    metrics_of : mapping
        ``{pipeline: metrics}``; a pipeline missing here makes its rows ``not run``.
    """
    rows = []
    for c in claims:
        metrics = metrics_of.get(c["pipeline"], {})
        state, ours = verdict(c, metrics)
        thesis = c["thesis"]
        shown = "" if ours is None else f"{ours:.6g}"
        if c["check"] == "interval_within" and ours is not None:
            shown = f"[{ours:.4g}, {float(metrics[c['metric_high']]):.4g}]"
        rows.append({
            "id": c["id"], "kind": c["kind"], "claim": c["claim"], "source": c["source"],
            "value_source": c["value_source"],
            "thesis": "" if thesis is None else f"{float(thesis):g}",
            "ours": shown,
            "unit": c.get("unit", ""), "rule": rule_text(c), "reproduced": state,
            "note": c.get("note", ""),
        })
    return pd.DataFrame(rows)
