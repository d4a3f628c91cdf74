"""Numerical sensitivity of the time-domain passages (``railmbs validate --study numerics``).

The same passages (same seeds, hence the same roughness profile at the same place and time) are
rerun with one numerical setting changed at a time -- half the time step, half the rail element
length, a track 20 m longer, end zones twice as long -- and each variant is compared sample by
sample with its own frequency-domain prediction (:func:`validation.compare.deterministic`). A
setting whose refinement lowers the rms difference is where the remaining difference of the
baseline comes from; one that changes nothing is converged.
"""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from dataclasses import dataclass, field
from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from railmbs.plan import make_plan
from validation import compare as cmp
from validation.ensemble import EnsembleStore, run_ensembles
from validation.passages import PassageFunction, td_passage
from validation.prediction import build_prediction
from validation.records import WHEEL_QUANTITIES

if TYPE_CHECKING:
    from frequency.scenario import Scenario

__all__ = ["VariantComparison", "NumericsVariant", "NumericsStudy", "variants", "run_numerics"]


@dataclass(frozen=True)
class VariantComparison:
    """Same-realisation comparison of one quantity of a variant with its prediction.

    Attributes
    ----------
    rms_difference, rms_difference_no_lines : float
        Normalised rms difference with and without the passing lines [-].
    sigma_ratio : float
        sigma_TD / sigma_FD of passage 0 [-].
    """

    rms_difference: float
    rms_difference_no_lines: float | None
    sigma_ratio: float


@dataclass
class NumericsVariant:
    """One variant of the study: what changed and, if any passage ran, the comparisons.

    Attributes
    ----------
    changes : dict
        ``[simulation]`` keys changed.
    failed : dict
        Passage index -> error.
    wall_per_passage_s, element_length_m, time_step_s : float or None
        Mean wall time of a passage [s], rail element length [m], time step [s].
    quantities : dict or None
        Quantity -> :class:`VariantComparison` (None when every passage failed).
    """

    changes: dict[str, Any]
    failed: dict[int, str]
    wall_per_passage_s: float | None = None
    element_length_m: float | None = None
    time_step_s: float | None = None
    quantities: dict[str, VariantComparison] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of the variant."""
        if self.quantities is None:
            return {"changes": self.changes, "failed": self.failed}
        return {"changes": self.changes, "failed": self.failed,
                "wall_per_passage_s": self.wall_per_passage_s,
                "element_length_m": self.element_length_m, "time_step_s": self.time_step_s,
                "quantities": {n: dataclasses.asdict(q) for n, q in self.quantities.items()}}


@dataclass
class NumericsStudy:
    """Result of :func:`run_numerics`: the prediction kind compared against and the variants."""

    reference: str
    passages: int
    variants: dict[str, NumericsVariant] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (the ``numerics`` entry of ``validation.json``)."""
        return {"reference": self.reference, "passages": self.passages,
                "variants": {k: v.to_dict() for k, v in self.variants.items()}}


def variants(scenario: Scenario, contact: str = "linear"
             ) -> dict[str, tuple[Scenario, dict[str, float]]]:
    """Baseline and refined copies of ``scenario`` (``[simulation]`` changed) by label."""
    plan = make_plan(scenario, seed=0, contact=contact)
    sim = scenario.simulation
    base = {"time_step": plan.h, "element_length": plan.le, "track_length": plan.track_length}
    changes: dict[str, dict[str, float]] = {
        "baseline": {},
        "time step / 2": {"time_step": plan.h / 2},
        "element length / 2": {"element_length": plan.le / 2},
        "track + 20 m": {"track_length": plan.track_length + 20.0},
        "end zones x 2": {"end_zone_length": 2 * sim.end_zone_length,
                          "track_length": plan.track_length + 2 * sim.end_zone_length},
    }
    out = {}
    for label, ch in changes.items():
        upd = dict(base)
        upd.update(ch)
        out[label] = (scenario.model_copy(update={"simulation": sim.model_copy(update=upd)}), ch)
    return out


def run_numerics(scenario: Scenario, outdir: str | Path, executor: Executor | None = None,
                 passage_fn: PassageFunction = td_passage, passages: int = 3,
                 progress: bool = True, names: Sequence[str] = tuple(WHEEL_QUANTITIES)
                 ) -> NumericsStudy:
    """Run the variants and compare each with its frequency-domain prediction.

    Returns
    -------
    NumericsStudy
        Per variant the changes, the wall time per passage and per quantity the rms difference
        (with and without the passing lines) and the same-realisation sigma ratio.
    """
    vs = scenario.validation
    contact = vs.contact
    var = variants(scenario, contact)
    engine = f"{passage_fn.__module__}.{passage_fn.__qualname__}"
    specs = {}
    for label, (sc, ch) in var.items():
        key = "num-" + "".join(c if c.isalnum() else "_" for c in label)
        store = EnsembleStore(Path(outdir) / "passages" / key,
                              {"scenario": sc.model_dump(mode="json"), "contact": contact,
                               "engine": engine})
        specs[label] = (functools.partial(passage_fn, sc, contact=contact, defects=None),
                        passages, vs.seed, store)
    runs = run_ensembles(specs, executor, progress=progress, desc="numerics passages")
    ref = "moving" if scenario.track.support == "continuous" else "standing"
    out = NumericsStudy(ref, passages)
    for label, (sc, ch) in var.items():
        recs = runs[label].records
        if not recs:
            out.variants[label] = NumericsVariant(ch, runs[label].failed)
            continue
        pred = build_prediction(sc, recs[0].dt, recs[0].t.size, pad_time=vs.pad_time,
                                moving=ref == "moving")
        le = recs[0].info.get("element_length")
        lines = cmp.discretisation_lines(sc, pred.speed, le, pred.f_hz[-1])
        det = cmp.deterministic(recs, pred, ref, list(names), lines_hz=lines)
        walls = [w for r in recs if (w := r.info.get("wall_passage"))]
        out.variants[label] = NumericsVariant(
            ch, runs[label].failed,
            wall_per_passage_s=float(np.mean(walls)) if walls else None,
            element_length_m=le, time_step_s=recs[0].dt,
            quantities={n: VariantComparison(d["rms_difference"], d["rms_difference_no_lines"],
                                             d["sigma_td"][0] / d["sigma_fd"][0])
                        for n, d in det.items()})
    return out
