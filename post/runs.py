"""Long runs that survive a stop: keep a finished run, continue a stopped one from its checkpoint.

Used by ./fsi study (post/study.py) and ./fsi validate stability (post/validate.py), whose runs
take hours here and span sessions. A run in OUT is launched with its case and overrides recorded
beside it (OUT.pending.json: beside, because a new launch moves an existing OUT aside). Next time:
  - OUT/summary.json says "completed" and the record matches: the run is kept;
  - the record matches and OUT/checkpoint/latest exists (the run had time.checkpoint_interval):
    `fsi-coupler launch --resume OUT` continues it (bitwise the same as an uninterrupted run:
    tests/coupled/check_restart.py), and its summary's wall time is the launches' sum up to the
    checkpoint plus the last launch;
  - otherwise it is launched afresh.
"Matches" compares the case and the effective settings (a later override wins, as in the
launcher), ignoring NEUTRAL_KEYS, which change how a run is kept, not what it computes.
"""
import json
import os

NEUTRAL_KEYS = {"time.checkpoint_interval"}


def settings(overrides):
    """The effective KEY -> VALUE of a list of overrides (a later one wins, as in the launcher):
    `--set fluid.l0=0.005` and a varied fluid.l0 = 0.005 are the same run."""
    kv = dict(s.split("=", 1) for s in overrides)
    return {k: v for k, v in kv.items() if k not in NEUTRAL_KEYS}


def _record(out):
    try:
        with open(out + ".pending.json") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _matches(out, case, overrides):
    rec = _record(out)
    if rec is None or settings(rec.get("overrides", [])) != settings(overrides):
        return False
    # records written by the study before session 8 name no case (its runs share one)
    return case is None or rec.get("case") in (None, os.path.abspath(case))


def completed(out, case, overrides):
    """Whether OUT holds a finished run of this case and these overrides."""
    try:
        with open(os.path.join(out, "summary.json")) as f:
            done = json.load(f).get("status") == "completed"
    except (OSError, ValueError):
        return False
    return done and _matches(out, case, overrides)


def resumable(out, case, overrides):
    """Whether OUT holds a stopped run of this case and these overrides with a checkpoint."""
    return _matches(out, case, overrides) and os.path.exists(os.path.join(out, "checkpoint", "latest"))


def command(bin_dir, case, out, overrides):
    """The launcher command that continues OUT if it can, else starts it (recording the run);
    returns (command, resumed)."""
    if resumable(out, case, overrides):
        return [os.path.join(bin_dir, "fsi-coupler"), "launch", "--resume", out], True
    cmd = [os.path.join(bin_dir, "fsi-coupler"), "launch", case, "--out", out]
    for s in overrides:
        cmd += ["--set", s]
    parent = os.path.dirname(os.path.abspath(out))
    os.makedirs(parent, exist_ok=True)
    with open(out + ".pending.json", "w") as f:
        json.dump({"case": os.path.abspath(case), "overrides": list(overrides)}, f, indent=1)
    return cmd, False
