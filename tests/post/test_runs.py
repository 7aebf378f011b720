#!/usr/bin/python3
"""post/runs.py's choice for a long run's folder (no simulation: folders made by hand):
  - nothing there: a fresh launch, with the case and overrides recorded beside OUT;
  - the record matches and a checkpoint exists: --resume OUT;
  - the same, but a later time.end wanted: --resume OUT --set time.end=LATER, and the record is
    the run's (the shorter one) until finished() says the extension succeeded;
  - a different setting (or a shorter time.end, or another case): a fresh launch;
  - time.checkpoint_interval alone differs: the same run;
  - completed(): summary.json "completed" and a matching record only.

    test_runs.py
"""
import json
import os
import sys
import tempfile
from pathlib import Path

from harness import check, exit_code  # tests/post/harness.py; puts post/ on the path
import runs  # noqa: E402


def main():
    with tempfile.TemporaryDirectory() as d:
        case, other = os.path.join(d, "cases", "a"), os.path.join(d, "cases", "b")
        out = os.path.join(d, "runs", "r")
        base = ["fluid.l0=0.004", "time.end=2.0", "time.checkpoint_interval=0.1"]
        cmd, resumed = runs.command("bin", case, out, base)
        check(not resumed and cmd[2] == case and "--out" in cmd, f"empty folder: fresh launch {cmd[1:4]}")
        check(json.loads(Path(out + ".pending.json").read_text())["overrides"] == base, "the run is recorded")
        os.makedirs(os.path.join(out, "checkpoint"))
        Path(out, "checkpoint", "latest").write_text("19000\n")
        cmd, resumed = runs.command("bin", case, out, base)
        check(resumed and cmd[2:] == ["--resume", out], f"stopped with a checkpoint: {cmd[2:]}")
        cmd, resumed = runs.command("bin", case, out, ["time.checkpoint_interval=0.5"] + base[:2])
        check(resumed and cmd[2:] == ["--resume", out], "another checkpoint interval: the same run")
        longer = ["fluid.l0=0.004", "time.end=11.68", "time.checkpoint_interval=0.1"]
        cmd, resumed = runs.command("bin", case, out, longer)
        check(resumed and cmd[2:] == ["--resume", out, "--set", "time.end=11.68"], f"a later end: {cmd[2:]}")
        check(json.loads(Path(out + ".pending.json").read_text())["overrides"] == base,
              "the record stays the shorter run's until the extension succeeds")
        Path(out, "summary.json").write_text(json.dumps({"status": "completed"}))
        check(runs.completed(out, case, base) and not runs.completed(out, case, longer),
              "completed: the recorded run only")
        runs.finished(out, case, longer)
        check(runs.completed(out, case, longer), "after finished(): the extended run is the completed one")
        for label, ov, c in (("a shorter end", ["fluid.l0=0.004", "time.end=1.0"], case),
                             ("another l0", ["fluid.l0=0.005", "time.end=11.68"], case),
                             ("another case", longer, other)):
            # a fresh launch re-records the folder: restore the longer record after each
            runs.finished(out, case, longer)
            cmd, resumed = runs.command("bin", c, out, ov)
            check(not resumed and "--out" in cmd, f"{label}: fresh launch")
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
