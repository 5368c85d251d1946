"""Regenerate docs/report-first-screen.png, the README's picture of the report's first screen.

    python3 docs/screenshot.py [REPORT_DIR]     # default reports/latest (run `attsync-verify report` first)

It opens REPORT_DIR/index.html in headless Chromium (Debian's /usr/bin/chromium, as the browser tests use) at a
1100 x 820 window and saves the first screen.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "report-first-screen.png"


def main(argv: list[str]) -> int:
    report = Path(argv[0] if argv else HERE.parent / "reports" / "latest") / "index.html"
    if not report.is_file():
        print(f"no report at {report}: run `attsync-verify report` first", file=sys.stderr)
        return 2
    browser = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if browser is None:
        print("no Chromium found (Debian: apt-get install chromium)", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                        f"--user-data-dir={profile}", "--window-size=1100,820", f"--screenshot={OUT}",
                        report.resolve().as_uri()], check=True, capture_output=True, timeout=120)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
