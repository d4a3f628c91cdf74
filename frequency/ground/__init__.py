"""Ground-borne vibration: half-space Green's function, track-to-ground transfer, levels, records.

Modules: :mod:`~frequency.ground.halfspace` (Green's function by Hankel-transform integration),
:mod:`~frequency.ground.footprint` (load spread over the sleeper footprint),
:mod:`~frequency.ground.source` (force into the ground at every sleeper from every wheel),
:mod:`~frequency.ground.track_to_ground` (passage-averaged S_ww; the eq. 3.1 form),
:mod:`~frequency.ground.levels` (rms, one-third-octave levels, DIN 4150-2 KB),
:mod:`~frequency.ground.measurements` (reading measured records),
:mod:`~frequency.ground.estimation` (Welch spectra, FRF estimators, Rayleigh speed, damping),
:mod:`~frequency.ground.layered` (layers over a half-space),
:mod:`~frequency.ground.building` (floor response of a screening building model),
:mod:`~frequency.ground.files` (CSV/JSON writers), :mod:`~frequency.ground.plotting` (figures).
Conventions: ``docs/conventions.md``; theory: ``docs/ground.md``.
"""
