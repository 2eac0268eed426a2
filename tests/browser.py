"""A real headless browser's view of a page: its layout measured, a screenshot taken."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

#: Flags for Chromium on a closed network, as root, without a display.
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars")  # fmt: skip

_PROBE = """<script>
window.addEventListener("load", () => {
  const page = document.documentElement.clientWidth;
  const wide = [...document.querySelectorAll("table")].map(t => t.getBoundingClientRect().width);
  const stderr = document.querySelectorAll('[data-mime-type="application/vnd.jupyter.stderr"]');
  document.title = "PROBE" + JSON.stringify({
    page: page, scroll: document.documentElement.scrollWidth,
    height: document.documentElement.scrollHeight, tables: wide.length,
    widest_table: Math.max(0, ...wide), stderr: stderr.length,
  });
});
</script>"""


def chromium() -> str | None:
    """The Chromium executable on this machine, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        if path := shutil.which(name):
            return path
    return None


def layout(html: Path, work: Path, *, width: int = 1280, height: int = 900) -> dict:
    """Open ``html`` at ``width`` px: page and table widths, stderr boxes, a screenshot.

    Returns ``page`` (viewport width), ``scroll`` (the document's scroll width: above
    ``page`` means a horizontal scroll bar), ``widest_table``, ``tables``, ``stderr``
    (output boxes of the stderr stream), ``height`` and ``screenshot`` (its path).
    """
    exe = chromium()
    if exe is None:
        raise FileNotFoundError("no Chromium on this machine (Debian: apt install chromium)")
    work.mkdir(parents=True, exist_ok=True)
    probe = work / "probe.html"
    text = html.read_text(encoding="utf-8")
    probe.write_text(text.replace("</body>", _PROBE + "</body>", 1), encoding="utf-8")
    common = [exe, *FLAGS, f"--user-data-dir={work / 'profile'}",
              f"--window-size={width},{height}", "--virtual-time-budget=10000"]  # fmt: skip
    dom = subprocess.run([*common, "--dump-dom", probe.as_uri()], capture_output=True,
                         text=True, timeout=120, check=True).stdout  # fmt: skip
    found = re.search(r"<title>PROBE(\{.*?\})</title>", dom)
    if not found:
        raise RuntimeError(f"the probe did not run in Chromium; its DOM starts {dom[:200]!r}")
    out = json.loads(found.group(1).replace("&quot;", '"'))
    shot = work / "screenshot.png"
    subprocess.run([*common, f"--screenshot={shot}", probe.as_uri()], capture_output=True,
                   timeout=120, check=True)  # fmt: skip
    out["screenshot"] = shot
    return out
