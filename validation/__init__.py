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
:mod:`validation.policy`
    The tolerance table, the pass/fail/unresolved statuses and the acceptance verdict.
:mod:`validation.linearity`
    Hertz against linear contact, roughness scaling, speeds, wheel flat.
:mod:`validation.plots`, :mod:`validation.report`
    Figures (matplotlib, Agg) and ``validation.json`` / ``report.md`` / ``report.html``.
:mod:`validation.pipeline`
    ``railmbs validate``: the acceptance case and the orchestration.
"""
