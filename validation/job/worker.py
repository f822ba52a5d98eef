"""``python -m validation.job.worker JOB``: one scene in a child process of the harness (validation.job.execute).

JOB is a pickle the harness wrote ({"scene", "folder", "progress", "fresh"}); the worker writes the scene's files
and entry.json into folder.  SIGINT, SIGTERM and SIGHUP stop it cleanly: its LIGGGHTS child is killed
and its temporary folders removed on the way out (validation.run.lifecycle); it exits 128 + the signal.
"""
from __future__ import annotations

import pickle
import sys
from pathlib import Path

from validation.job.scene import scene_entry
from validation.run.lifecycle import Interrupted, install_signal_handlers


def main(argv=None) -> int:
    install_signal_handlers()
    try:
        job = pickle.loads(Path((argv or sys.argv[1:])[0]).read_bytes())
        scene_entry(job["scene"], Path(job["folder"]), progress=job["progress"], fresh=job.get("fresh", False))
    except Interrupted as e:
        return e.exit_status
    return 0


if __name__ == "__main__":
    sys.exit(main())
