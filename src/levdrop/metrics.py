"""The study's metrics and the tolerance gate.

Every pipeline step that measures something writes a list of metric records
(``Metric``) to JSON.  ``data/reference/tolerances.yaml`` holds, for EVERY metric name,
how it is judged and why (``Band``); a judgement may differ for the reduced CI profile
(``ci:`` entry, with its own reason).  ``gate`` joins the two into one table and lists
every failure.  A judgement whose name holds "*" covers every metric it matches (fnmatch),
e.g. one band for each radius of a sweep; it fails when no metric matches it, unless it is
``optional: true`` (metrics that exist only when the user asks for them: a user sweep).

The status vocabulary (``STATUS_TEXT``), one status per metric:

* ``pass`` / ``FAIL``: the value against a band, ``min``/``max`` or ``rel`` (relative to
  the metric's theory value: ``|value / theory - 1| <= rel``);
* ``explained`` ("differs, explained"): the value differs from its reference for a reason
  written down, and ``explained_by`` names the gated checks that show it; every one of
  them must itself be a metric that passes, or this metric FAILs;
* ``pending`` ("differs, explanation pending"): as explained, but the check that will show
  it is still being built (``issue:`` names the issue);
* ``unexplained`` ("differs, unexplained"): the reason says what is known and what is not;
* ``measured`` (no reference): a cost, a diagnostic or a number that feeds an explanation;
  it has nothing to be judged against, and its reason says so.

A metric that carries one of the article's numbers is judged a second time, against the
article (``article:`` entry of its judgement, column ``article_status``): ``agrees``
(``|value / article - 1| <= rel``), ``explained`` (``explained_by`` as above; with
``factor`` and ``factor_rel`` the explanation predicts the article's number,
``|factor value / article - 1| <= factor_rel``, and the gate checks that too),
``pending`` or ``unexplained``.  The gate FAILs on a metric without a judgement and on an
article number without an article status: nothing is silently "reported".
"""

from __future__ import annotations

import fnmatch
import math
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Iterable

import yaml

from . import io

# what each status means to a reader (the report shows these words)
STATUS_TEXT = {
    "pass": "pass",
    "FAIL": "FAIL",
    "agrees": "agrees",
    "explained": "differs, explained",
    "pending": "differs, explanation pending",
    "unexplained": "differs, unexplained",
    "measured": "measured (no reference)",
}
BAND_STATUSES = ("explained", "pending", "unexplained", "measured")  # a judgement's status: without a band
ARTICLE_STATUSES = ("agrees", "explained", "pending", "unexplained")


@dataclass(frozen=True)
class Metric:
    name: str
    value: float
    unit: str
    figure: str
    article: float | None = None  # the article's value, if it reports one
    theory: float | None = None  # the independent reference, if any
    note: str = ""


def write_metrics(path: str | Path, metrics: Iterable[Metric], extra: dict | None = None) -> None:
    data = {"metrics": [asdict(m) for m in metrics]}
    if extra:
        data.update(extra)
    io.write_json(path, data)


def read_metrics(paths: Iterable[str | Path]) -> list[Metric]:
    out = []
    for p in paths:
        for rec in io.read_json(p)["metrics"]:
            out.append(Metric(**rec))
    return out


@dataclass(frozen=True)
class ArticleJudgement:
    """How a metric compares with the article's number (see the module docstring)."""

    status: str
    reason: str
    rel: float | None = None  # agrees: |value / article - 1| <= rel
    explained_by: tuple[str, ...] = ()
    factor: float | None = None  # explained: the explanation predicts article = factor * value ...
    factor_rel: float | None = None  # ... within this relative tolerance
    issue: int | None = None  # pending: the issue that builds the explaining check
    summary: str = ""  # a few words for the report's first screen


@dataclass(frozen=True)
class Band:
    """A metric's judgement: a band (min, max, rel) or a status without one, and its reason."""

    name: str
    min: float | None
    max: float | None
    reason: str
    rel: float | None = None  # band relative to the metric's theory value
    status: str = "band"  # "band", or one of BAND_STATUSES
    explained_by: tuple[str, ...] = ()
    issue: int | None = None
    article: ArticleJudgement | None = None
    summary: str = ""  # a few words for the report's first screen
    optional: bool = False  # its metrics exist only when the user asks for them (no failure if absent)

    def describe(self) -> str:
        if self.status != "band":
            if self.status == "explained":
                return "explained by " + ", ".join(self.explained_by)
            if self.status == "pending":
                return f"explanation pending (issue {self.issue})"
            return STATUS_TEXT[self.status]
        if self.rel is not None:
            return f"within {100 * self.rel:g} % of theory"
        if self.min is not None and self.max is not None:
            return f"[{self.min:g}, {self.max:g}]"
        if self.max is not None:
            return f"<= {self.max:g}"
        return f">= {self.min:g}"

    def miss(self, value: float, theory: float | None = None) -> float:
        """How far ``value`` lies outside the band (0 inside; inf for NaN or a missing theory)."""
        if value is None or not math.isfinite(value):
            return math.inf
        if self.rel is not None:
            if theory is None or not math.isfinite(theory) or theory == 0:
                return math.inf
            return max(0.0, abs(value / theory - 1.0) - self.rel)
        if self.min is not None and value < self.min:
            return self.min - value
        if self.max is not None and value > self.max:
            return value - self.max
        return 0.0


def _names(spec, key: str) -> tuple[str, ...]:
    v = spec.get(key) or ()
    return (v,) if isinstance(v, str) else tuple(v)


def _article(path, name: str, spec) -> ArticleJudgement | None:
    if spec is None:
        return None
    status = spec.get("status")
    if status not in ARTICLE_STATUSES:
        raise ValueError(f"{path}: {name}: article status must be one of {', '.join(ARTICLE_STATUSES)}")
    if not spec.get("reason"):
        raise ValueError(f"{path}: {name}: an article status needs a reason")
    judged = ArticleJudgement(
        status,
        spec["reason"],
        spec.get("rel"),
        _names(spec, "explained_by"),
        spec.get("factor"),
        spec.get("factor_rel"),
        spec.get("issue"),
        spec.get("summary", ""),
    )
    if status == "agrees" and judged.rel is None:
        raise ValueError(f"{path}: {name}: 'agrees' needs rel (the relative band and its reason)")
    if status == "explained" and not judged.explained_by:
        raise ValueError(f"{path}: {name}: an explained difference needs explained_by (the checks)")
    if status == "pending" and judged.issue is None:
        raise ValueError(f"{path}: {name}: a pending explanation needs the issue that builds it")
    if (judged.factor is None) != (judged.factor_rel is None):
        raise ValueError(f"{path}: {name}: factor and factor_rel go together")
    return judged


def load_bands(path: str | Path, profile: str = "full") -> dict[str, Band]:
    """Judgements by metric name; a metric's ``ci:`` entry replaces its keys under profile ci."""
    raw = yaml.safe_load(Path(path).read_text()) or {}
    bands = {}
    for name, spec in raw.items():
        if profile != "full" and isinstance(spec.get(profile), dict):
            over = spec[profile]
            if over.get("skip"):
                # not measured in this profile (the reason says why); no band, no failure
                if not over.get("reason"):
                    raise ValueError(f"{path}: {name}: a skipped band needs a reason")
                continue
            spec = {**spec, **over, "reason": over.get("reason", spec.get("reason", ""))}
        if "reason" not in spec or not spec["reason"]:
            raise ValueError(f"{path}: {name}: every tolerance band needs a reason")
        status = spec.get("status", "band")
        has_band = any(spec.get(k) is not None for k in ("min", "max", "rel"))
        if status == "band" and not has_band:
            raise ValueError(
                f"{path}: {name}: needs a band (min, max or rel) or a status ({', '.join(BAND_STATUSES)})"
            )
        if status != "band" and (status not in BAND_STATUSES or has_band):
            raise ValueError(f"{path}: {name}: status {status!r} takes no band ({', '.join(BAND_STATUSES)})")
        band = Band(
            name,
            spec.get("min"),
            spec.get("max"),
            spec["reason"],
            spec.get("rel"),
            status,
            _names(spec, "explained_by"),
            spec.get("issue"),
            _article(path, name, spec.get("article")),
            spec.get("summary", ""),
            bool(spec.get("optional", False)),
        )
        if status == "explained" and not band.explained_by:
            raise ValueError(f"{path}: {name}: an explained difference needs explained_by (the checks)")
        if status == "pending" and band.issue is None:
            raise ValueError(f"{path}: {name}: a pending explanation needs the issue that builds it")
        bands[name] = band
    return bands


def _deviation(value, ref) -> float | None:
    if ref is None or value is None or not math.isfinite(value) or ref == 0:
        return None
    return value / ref - 1.0


def _bind(names: tuple[str, ...], pattern: str, metric_name: str) -> tuple[str, ...]:
    """``explained_by`` of a pattern band for one metric: the part of the metric's name that
    the pattern's "*" matched replaces the "*" of each explaining name."""
    if "*" not in pattern:
        return names
    head, _, tail = pattern.partition("*")
    star = metric_name[len(head) : len(metric_name) - len(tail) if tail else None]
    return tuple(n.replace("*", star) for n in names)


@dataclass
class _Row:
    metric: Metric
    band: Band | None
    status: str = ""
    tolerance: str = ""
    explainers: tuple[str, ...] = ()
    article_status: str = ""
    article_explainers: tuple[str, ...] = ()
    messages: list[str] = field(default_factory=list)


def gate(metrics: list[Metric], bands: dict[str, Band]) -> tuple[list[dict], list[str]]:
    """Rows of the metrics table and the failure messages (empty when all pass)."""
    patterns = {name: b for name, b in bands.items() if "*" in name}
    matched: set[str] = set()
    rows: list[_Row] = []
    for m in metrics:
        band = bands.get(m.name)
        if band is None:
            # a band named with "*" covers a family (torque_error_a*mm: every radius of the sweep)
            band = next((b for pat, b in patterns.items() if fnmatch.fnmatchcase(m.name, pat)), None)
            if band is not None:
                matched.add(band.name)
        row = _Row(m, band)
        if band is None:
            row.status = "FAIL"
            row.messages.append(
                f"{m.name}: no judgement in the tolerances (every metric needs a band or a status with "
                f"its reason) ({m.figure})"
            )
        elif band.status == "band":
            row.tolerance = band.describe()
            miss = band.miss(m.value, m.theory)
            row.status = "pass" if miss == 0 else "FAIL"
            if miss:
                what = f"{row.tolerance} (theory {m.theory})" if band.rel is not None else row.tolerance
                # a value that is missing or NaN (JSON null: an order with nothing to fit) fails by inf
                value = "NaN" if m.value is None else f"{m.value:.6g}"
                row.messages.append(
                    f"{m.name} = {value} {m.unit} is outside {what} by {miss:.3g} ({m.figure})"
                )
        else:
            row.status = band.status
            row.explainers = _bind(band.explained_by, band.name, m.name)
            row.tolerance = (
                "explained by " + ", ".join(row.explainers) if band.status == "explained" else band.describe()
            )
        if band is not None and band.article is not None:
            row.article_explainers = _bind(band.article.explained_by, band.name, m.name)
        rows.append(row)
    status_of = {r.metric.name: r.status for r in rows}

    def unexplained_by(names: tuple[str, ...]) -> list[str]:
        return [f"{n} ({status_of.get(n, 'not measured')})" for n in names if status_of.get(n) != "pass"]

    failures: list[str] = []
    table: list[dict] = []
    for row in rows:
        m, band = row.metric, row.band
        if row.status == "explained":
            bad = unexplained_by(row.explainers)
            if bad:
                row.status = "FAIL"
                row.messages.append(
                    f"{m.name}: its explanation rests on checks that do not pass: {', '.join(bad)}"
                )
        art = band.article if band is not None else None
        if m.article is not None and art is None:
            row.article_status = "FAIL"
            if band is not None:  # (a metric with no judgement at all has its message already)
                row.messages.append(
                    f"{m.name}: the article's number {m.article:g} {m.unit} has no status "
                    f"(agrees / explained / pending / unexplained) in the tolerances ({m.figure})"
                )
        elif art is not None and m.article is None:
            row.article_status = "FAIL"
            row.messages.append(f"{m.name}: has an article status but no article value ({m.figure})")
        elif art is not None:
            dev = _deviation(m.value, m.article)
            row.article_status = art.status
            if art.status == "agrees" and (dev is None or abs(dev) > art.rel):
                row.article_status = "FAIL"
                row.messages.append(
                    f"{m.name} = {m.value:.6g} {m.unit} does not agree with the article's {m.article:g}: "
                    f"{'n/a' if dev is None else f'{100 * dev:+.1f} %'}, band {100 * art.rel:g} %"
                )
            if art.status == "explained":
                bad = unexplained_by(row.article_explainers)
                if bad:
                    row.article_status = "FAIL"
                    row.messages.append(
                        f"{m.name}: the explanation of its difference from the article rests on checks "
                        f"that do not pass: {', '.join(bad)}"
                    )
                if art.factor is not None:
                    pred = _deviation(art.factor * m.value, m.article)
                    if pred is None or abs(pred) > art.factor_rel:
                        row.article_status = "FAIL"
                        row.messages.append(
                            f"{m.name}: the explanation predicts the article's {m.article:g} as "
                            f"{art.factor:g} x {m.value:.4g} = {art.factor * m.value:.4g}, "
                            f"outside {100 * art.factor_rel:g} %"
                        )
        failures += row.messages
        table.append(
            {
                **asdict(m),
                "tolerance": row.tolerance,
                "status": row.status,
                "reason": band.reason if band else "",
                "explained_by": " ".join(row.explainers),
                "deviation_theory": _deviation(m.value, m.theory),
                "deviation_article": _deviation(m.value, m.article),
                "article_status": row.article_status,
                "article_reason": art.reason if art else "",
                "article_explained_by": " ".join(row.article_explainers),
                # what the explanation predicts for the article's number (factor x value)
                "article_prediction": art.factor * m.value if art is not None and art.factor else None,
                "summary": band.summary if band else "",
                "article_summary": art.summary if art else "",
            }
        )
    measured = {m.name for m in metrics}
    for name, band in bands.items():
        if name not in measured and name not in matched and not band.optional:
            failures.append(f"{name}: has a tolerance band but no step measured it")
            table.append(
                {
                    **asdict(Metric(name, math.nan, "", "not measured")),
                    "tolerance": band.describe(),
                    "status": "FAIL",
                    "reason": band.reason,
                    "explained_by": "",
                    "deviation_theory": None,
                    "deviation_article": None,
                    "article_status": "",
                    "article_reason": "",
                    "article_explained_by": "",
                    "article_prediction": None,
                    "summary": band.summary,
                    "article_summary": "",
                }
            )
    return table, failures


def status_counts(rows: list[dict]) -> dict[str, Counter]:
    """Counts by status: of the metrics' own judgements and of the article comparisons."""
    return {
        "metrics": Counter(r["status"] for r in rows),
        "article": Counter(r["article_status"] for r in rows if r.get("article_status")),
    }


def describe_counts(counts: Counter, order=tuple(STATUS_TEXT)) -> str:
    """'60 pass, 12 differs, explained, ...' in the vocabulary's order (zero counts left out)."""
    return ", ".join(f"{counts[s]} {STATUS_TEXT.get(s, s)}" for s in order if counts.get(s))
