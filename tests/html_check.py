"""Checks of the self-contained report.html files (used by the report tests).

* :func:`check_report_html`: always; parses the page with :mod:`html.parser`, requires every
  ``<img>`` to be an embedded ``data:image/png;base64`` URI and decodes it (PNG signature);
* :func:`render`: where Debian's ``chromium`` is installed (``.ci/run`` installs it when the
  package manager is reachable), loads the page headless, reports how many images loaded
  (``naturalWidth > 0``) and the rendered text, and keeps a screenshot under
  ``tests/artefacts/`` (gitignored).
"""
from __future__ import annotations

import base64
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"  # ISO/IEC 15948, section 5.2
ARTEFACTS = Path(__file__).parent / "artefacts"

_LOAD_PROBE = (
    "<script>window.addEventListener('load',function(){var im=document.images,ok=0;"
    "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}"
    "document.body.setAttribute('data-images-loaded',ok+'/'+im.length);});</script>"
)


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.text: list[str] = []
        self.ids: dict[str, str] = {}
        self._in: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src") or "")
        if "id" in a:
            self._in.append(a["id"])
            self.ids[a["id"]] = ""

    def handle_endtag(self, tag):
        if tag == "p" and self._in:
            self._in.pop()

    def handle_data(self, data):
        self.text.append(data)
        for i in self._in:
            self.ids[i] += data


def check_report_html(path: Path, min_images: int = 1) -> dict:
    """Parse ``path``; every image embedded and a decodable PNG. Returns images, text, ids."""
    page = _Page()
    page.feed(Path(path).read_text())
    page.close()
    assert len(page.images) >= min_images, f"{path}: {len(page.images)} images"
    for src in page.images:
        assert src.startswith("data:image/png;base64,"), f"{path}: image not embedded: {src[:60]}"
        data = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert data[:8] == PNG_MAGIC, f"{path}: embedded image is not a PNG"
    return {"images": len(page.images), "text": " ".join(" ".join(page.text).split()),
            "ids": page.ids}


def chromium() -> str:
    """The chromium executable, or skip the test with the reason."""
    exe = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists()
                                       else None)
    if exe is None:
        pytest.skip("chromium not installed (Debian package 'chromium'; .ci/run installs it "
                    "when apt-get can reach the archive)")
    return exe


def render(path: Path, name: str, tmp: Path) -> dict:
    """Render ``path`` in headless chromium: images loaded, visible text, screenshot file."""
    exe = chromium()
    probe = tmp / f"{name}.probe.html"
    probe.write_text(Path(path).read_text().replace("</body>", _LOAD_PROBE + "</body>"))
    common = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
              "--allow-file-access-from-files", "--virtual-time-budget=10000"]
    dom = subprocess.run(common + ["--dump-dom", probe.as_uri()], capture_output=True,
                         text=True, timeout=120, check=True).stdout
    ARTEFACTS.mkdir(exist_ok=True)
    shot = ARTEFACTS / f"{name}.png"
    shot.unlink(missing_ok=True)
    subprocess.run(common + [f"--screenshot={shot}", "--window-size=1280,2400", probe.as_uri()],
                   capture_output=True, text=True, timeout=120, check=True, cwd=tmp)
    m = re.search(r"data-images-loaded=\"(\d+)/(\d+)\"", dom)
    loaded = (int(m.group(1)), int(m.group(2))) if m else None
    text = re.sub(r"<[^>]+>", " ", re.sub(r"<(script|style)[^>]*>.*?</\1>", " ", dom, flags=re.S))
    return {"loaded": loaded, "text": " ".join(text.split()), "screenshot": shot}


def check_rendered(path: Path, name: str, tmp: Path, must_contain: str) -> dict:
    """:func:`render` and assert: every image loaded, ``must_contain`` shown, a screenshot."""
    out = render(path, name, tmp)
    assert out["loaded"] is not None, "the load probe did not run"
    ok, total = out["loaded"]
    assert total >= 1 and ok == total, f"{ok} of {total} images loaded"
    assert must_contain in out["text"], f"{must_contain!r} not in the rendered page"
    assert out["screenshot"].is_file()
    assert out["screenshot"].read_bytes()[:8] == PNG_MAGIC
    return out
