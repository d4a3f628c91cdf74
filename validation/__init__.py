"""Validation of the time-domain passages against the frequency-domain theory (eq. 2.10).

Modules
-------
:mod:`validation.records`
    One passage as plain arrays (:class:`PassageRecord`), its npz file, the adapter from
    :class:`railmbs.results.TimeResult`.
:mod:`validation.passages`
    Picklable passage functions run in the workers (the Exudyn model of :mod:`railmbs`).
:mod:`validation.ensemble`
    Seeds, executors (processes or Dask), the on-disk store and resumption.
:mod:`validation.statistics`
    Confidence intervals of standard deviations and Welch PSDs, ensemble sizing.
:mod:`validation.prediction`
    Frequency-domain predictions of the same records (deterministic filtering of each passage's
    roughness, band-weighted sigmas, expected Welch PSDs), standing and moving load.
:mod:`validation.compare`
    Deterministic and statistical comparisons, sleeper passing.
:mod:`validation.windows`
    Time step and evaluation window of a case's passages (:class:`Window`).
:mod:`validation.sizing`
    Ensemble size for which a correct model passes (:class:`Sizing`).
:mod:`validation.cases`
    One case: run or resume its ensemble, compare it with the frequency domain (:class:`CaseRun`).
:mod:`validation.policy`
    The tolerance table, the pass/fail/unresolved statuses of a case and the acceptance verdict.
:mod:`validation.summary`
    Typed results per quantity, case and run (:class:`ValidationResult`; ``to_dict()`` is
    ``validation.json``).
:mod:`validation.versions`
    Versions of Python and the libraries recorded in the report.
:mod:`validation.linearity`, :mod:`validation.numerics`
    Hertz against linear contact, roughness scaling, speeds, wheel flat; numerical sensitivity.
:mod:`validation.plots`, :mod:`validation.report`
    Figures (matplotlib, Agg) and ``report.md`` / ``report.html``.
:mod:`validation.pipeline`
    ``railmbs validate``: the acceptance case and the orchestration (:func:`validate`).
"""
