"""Bundled scenario files (TOML), installed as the package ``railmbs_scenarios``.

The repository keeps them at ``scenarios/`` for users to browse; ``pyproject.toml`` maps that folder
to the importable package ``railmbs_scenarios`` so that a plain (non-editable) install ships them as
package data. Read them through :func:`frequency.scenario.bundled_dir`, never by a path relative to
the source tree.
"""
