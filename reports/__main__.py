"""``python -m reports DIR``: render DIR/index.html and the scenes' figures from what the validation job wrote
(DIR/summary.json and DIR/scenes/<name>/).  Exit status 0 written, 1 a figure or the page failed (one line)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from reports.figures import write_figures
from reports.scene_report import write_index


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("python -m reports: error: give the validation job's output folder (it holds summary.json)",
              file=sys.stderr)
        return 2
    out = Path(argv[0])
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError) as e:
        print(f"python -m reports: error: cannot read {out / 'summary.json'}: {e}", file=sys.stderr)
        return 2
    try:
        write_figures(out, summary)
        write_index(out, summary)
    except Exception as e:          # any failure of a figure: one line, summary.json stays as it was
        print(f"python -m reports: error: the report of {out} failed: {type(e).__name__}: {e}".splitlines()[0],
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
