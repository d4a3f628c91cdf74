"""Self-contained report.html of ``frf`` and ``ground``, number formatting, console tables.

Every report is parsed (html.parser) and every embedded image decoded (PNG signature); where
Debian's chromium is installed the page is also rendered headless (every image loaded, the
headline in the rendered text, a screenshot kept in tests/artefacts/). The validate report is
checked the same way in tests/test_validation_pipeline.py.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from frequency.formatting import fmt_number, fmt_range, fmt_seconds, plural
from frequency.report_html import PNG_MAGIC, markdown_to_html, png_data_uri
from railmbs_cli.main import main

sys.path.insert(0, str(Path(__file__).parent))
from html_check import check_rendered, check_report_html  # noqa: E402

_PNG_1PX = bytes.fromhex(  # a 1 x 1 grey PNG, written by hand for the test
    "89504e470d0a1a0a0000000d4948445200000001000000010800000000"
    "3a7e9b550000000a49444154789c63680000008200816f3a4a3a0000000049454e44ae426082")


def test_numbers_one_format():
    """Four significant digits, trailing zeros kept; scientific outside [1e-3, 1e6)."""
    assert fmt_number(34.4) == "34.40"
    assert fmt_number(0.0001163) == "1.163e-04"
    assert fmt_number(8169.2) == "8169"
    assert fmt_number(25150.0, "N") == "25150 N"
    assert fmt_number(None) == "-"
    assert fmt_number(float("inf")) == "inf"
    # an interval never mixes notations (the "9.835e-04-0.001285")
    assert fmt_range(9.835e-4, 0.001285) == "9.835e-04 .. 1.285e-03"
    assert fmt_range(1.786, 2.274, "kN") == "1.786 .. 2.274 kN"
    assert fmt_range(167.75, 167.77) == "167.75 .. 167.77"  # narrow: digits until they differ
    assert plural(1, "wheel") == "1 wheel" and plural(4, "wheel") == "4 wheels"
    assert fmt_seconds(257.7) == "258 s" and fmt_seconds(0.306) == "0.31 s"


def test_markdown_to_html_embeds_images_and_marks_the_verdict(tmp_path):
    (tmp_path / "a.png").write_bytes(_PNG_1PX)
    md = "# T\n\n**acceptance: FAIL (x)**\n\n| q | unit |\n|---|---|\n| Q | kN |\n\n![cap](a.png)\n"
    page = markdown_to_html(md, "t", tmp_path)
    (tmp_path / "report.html").write_text(page)
    got = check_report_html(tmp_path / "report.html")
    assert got["images"] == 1
    assert got["ids"]["verdict"].startswith("acceptance: FAIL")
    assert "class='verdict fail'" in page
    # a missing file keeps its relative link (no crash), and non-PNG bytes are refused
    assert "src='b.png'" in markdown_to_html("![x](b.png)", "t", tmp_path)
    with pytest.raises(ValueError, match="PNG"):
        png_data_uri(b"GIF89a")
    assert png_data_uri(_PNG_1PX).startswith("data:image/png;base64,iVBOR")
    assert _PNG_1PX[:8] == PNG_MAGIC


def test_frf_report_html_self_contained(tmp_path, capsys):
    """The frf command: report.html with its three figures embedded, headline, units, provenance."""
    out = tmp_path / "frf"
    assert main(["frf", "-o", str(out), "--set", "speed_kmh=80"]) == 0
    console = capsys.readouterr().out
    assert "4 wheels" in console and "standard deviations (sigma)" in console
    assert "z: wheel-centre displacement" in console
    page = check_report_html(out / "report.html", min_images=3)
    text = page["text"]
    assert text.index("Design wheel force") < text.index("Standard deviations under each wheel")
    for item in ("code version", "speed_kmh=80", "command line", "kN", "mm", "m/s^2"):
        assert item in text, item
    assert "issue 4" not in text
    # the PNG files stay beside the report
    for f in ("wheel_force_psd.png", "rail_receptance.png", "sleeper_acceleration_psd.png"):
        assert (out / f).read_bytes()[:8] == PNG_MAGIC
    check_rendered(out / "report.html", "frf_report", tmp_path, "Design wheel force")


def test_ground_report_html_self_contained(tmp_path, capsys):
    """The ground command: report.html with the headline first, levels with units, figures."""
    out = tmp_path / "ground"
    assert main(["ground", "-o", str(out)]) == 0
    console = capsys.readouterr().out
    assert "v_rms [mm/s]" in console and "KB_eff [mm/s]" in console
    page = check_report_html(out / "report.html", min_images=4)
    text = page["text"]
    assert text.index("Headline: rms ground velocity") < text.index("Levels at each distance")
    assert "Lv [dB re 1e-9 m/s]" in text and "Provenance" in text
    check_rendered(out / "report.html", "ground_report", tmp_path,
                   "Headline: rms ground velocity")


def test_sweep_table_and_figure_name_parameter_and_unit(tmp_path, capsys):
    """The sweep names the key and its unit (not track__railpad__stiffness, not '(60.0,)')."""
    from frequency import plotting
    from frequency.scenario import read_toml, resolve_scenario_path
    from frequency.sweep import run_sweep
    from railmbs_cli.tables import sweep_table

    data = read_toml(resolve_scenario_path("one_axle_uic60"))
    ds = run_sweep(data, {"track.railpad.stiffness": [1e8, 2e8], "speed": [10.0, 20.0]},
                   "grid")
    table = sweep_table(ds)
    assert "track.railpad.stiffness [N/m]" in table and "speed [m/s]" in table
    assert "track__railpad" not in table and "2 cases" not in table and "4 cases" in table
    fig = plotting.sweep_figure(ds)
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert labels == ["speed = 10 m/s", "speed = 20 m/s"]
    assert fig.axes[-1].get_xlabel() == "track.railpad.stiffness [N/m]"
    # the legend is outside every panel: its box does not overlap any axes
    fig.canvas.draw()
    box = fig.legends[0].get_window_extent()
    assert not any(box.overlaps(ax.get_window_extent()) for ax in fig.axes)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_frf_psd_figure_is_log_log_over_the_band():
    """The frf PSD figures: log axes, frequency axis ending near the band (not at max_hz)."""
    from frequency import load_scenario, plotting, solve

    res = solve(load_scenario(None))
    fig = plotting.psd_figure(res, "Q")
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    band_top = res.quadrature.band_hz[1]
    assert ax.get_xlim()[1] == pytest.approx(1.1 * band_top, rel=0.02)
    assert ax.get_xlim()[1] < 0.5 * res.f_hz[-1]
    assert "N^2/Hz" in ax.get_ylabel() and "(N)" not in ax.get_ylabel()
    import matplotlib.pyplot as plt

    plt.close(fig)
    assert np.isfinite(band_top)


def test_validate_report_shows_the_standing_load_error(tmp_path):
    """The standing-load error of a validate run: table, figure, caption in report.html.

    The report from a ``ValidationResult`` carrying a :class:`StandingErrorStudy` with set
    numbers (the study's numbers: tests/test_linearity_discrete.py; the pipeline runs it with
    every discrete-support case, tests/test_validation_pipeline.py).
    """
    import frequency
    from validation import pipeline, report
    from validation.discrete_standing import StandingErrorStudy
    from validation.summary import ValidationResult

    sc = frequency.load_scenario("one_axle_uic60")
    cases = {}
    for v, em in ((20.0, -0.1239), (40.0, -0.1212)):
        m = 357.19 * v / 20
        e = {"moving": m, "sleeper": m * (1 + em), "midspan": m * 1.067,
             "bay_average": m * 1.0016}
        cases[f"{v:g}"] = {"M1": {**e, **{f"error_{k}": e[k] / m - 1 for k in
                                          ("sleeper", "midspan", "bay_average")}}}
    std = StandingErrorStudy(speeds=[20.0, 40.0], quantities=["M1"], units={"M1": "N m"},
                             cases=cases, nharm=2, nharm_bay=2, wall_s=3.2)
    res = ValidationResult(scenario=pipeline._scenario_info(sc, "one_axle_uic60"),
                           software={}, cases={}, acceptance=None, acceptance_case=True,
                           warnings=None, wall_s=1.0, created_utc="2026-12-18T00:00:00Z",
                           standing_error=std)
    d = res.to_dict()
    assert d["standing_error"]["units"] == {"M1": "N m"}
    report.write(d, {}, tmp_path, figures=True, progress=False)
    page = check_report_html(tmp_path / "report.html", min_images=1)
    text = page["text"]
    assert "Standing load on discrete support against the moving periodic model" in text
    assert "error bay average [%]" in text
    md = (tmp_path / "report.md").read_text()
    assert "| 20 | M1 | kN m | 0.3572 | 0.3129 | -12.39 | 0.3811 | +6.70 | 0.3578 | +0.16 |" in md
    assert "| 40 | M1 | kN m |" in md and f"only: {fmt_seconds(3.2)}" in md
    assert (tmp_path / "standing_error.png").read_bytes()[:8] == PNG_MAGIC
    assert "Error of the sigma of eq. 2.10's standing load" in text  # the figure's caption
    # the figure: a panel per variant, a bar per quantity and speed with the error in %
    import matplotlib.pyplot as plt

    from validation import plots

    fig = plots.standing_error(d["standing_error"])
    assert [ax.get_title() for ax in fig.axes] == [
        "standing load, wheel over a sleeper", "standing load, wheel mid-span",
        "standing load, PSD averaged over the bay"]
    heights = [b.get_height() for b in fig.axes[0].patches]
    assert heights == pytest.approx([-12.39, -12.12])
    plt.close(fig)
