#!/usr/bin/python3
"""Tests of `./fsi study` (post/study.py): a real two-variant study of a short scene, and the
convergence-order formula against closed-form values.

    test_study.py --work DIR      (uses the build in build/bin)

- cases/roof-beam-step cut to 0.2 s, --vary time.dt=1e-4,2e-4, reference "finest" (dt = 1e-4):
  study.csv, study.md, pareto.png and histories.png are written; the reference's own errors are exactly 0; the
  other variant's S2 amplitude error equals the one computed here independently from the two
  structure.h5 files (to 1e-12); a second invocation keeps both runs (resumes, runs nothing).
- one at a time: --vary time.dt=1e-4,2e-4 --add structure.solver=modal structure.modes=5,
  reference "finest" (= the base): three runs named base, time.dt=2e-4 and
  structure.solver=modal,structure.modes=5; the modal run's S2 amplitude error against the base
  equals the one computed here from its structure.h5 (to 1e-12); --add without
  --one-at-a-time is refused with a message naming the option; --report-only with a third dt
  (5e-5, then the "finest" reference) runs nothing, lists it "not run yet" and measures the
  errors against the base meanwhile.
- resume: a one-run study of cases/elastic-tank-hydrostatic (coupled, 0.1 s, a checkpoint every
  0.02 s) killed (SIGKILL to the study and its launcher's processes) after its first checkpoint;
  the same study again continues the run from that checkpoint (the coupler's "resuming at
  window" in the run's log, resumed_at_window in its record) instead of starting over, and the
  run's wall time is the launches' sum (> this launch's own); the same study with another
  time.checkpoint_interval keeps the run (the key changes how a run is kept, not what it
  computes).
- --cost-sample 0.02 --repeat 2 on that run: two copies continued from its last checkpoint
  (0.08 s) to 0.12 s; the row's sample is the median of the two wall times per simulated second
  (> 0), the run itself is unchanged and the copies gone; a second call keeps the sample.
- impact figures: a pressure history with one spike per 1 s period, against the same spikes 10 %
  higher and 0.01 s later: impacts = 0.10 and impact_time_s = 0.01 (to 1e-12 / 1e-9), impulse and
  period_impulse = 0.10 (to 1e-9); the same when the first period has no impact (it counts in
  none of them).
- convergence_figures(): p = 1 + t over 2 s gives peak 3, per-period maxima mean 2.499 (period
  1 s, dt 1 ms) and impulse 4 Pa s (exact for the trapezoid rule).
- observed_order(): f = 1 + 0.5 h^2 on h = 1, 2, 4 gives p = 2 and GCI = 1.25 * 1 / 3 (Roache
  1998, constant ratio); on h = 1, 1.5, 3 (non-constant ratio) p = 2 to 1e-9.
"""

import argparse
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(ROOT / "post"))
import study  # noqa: E402


def check(ok, what, failures):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True, type=Path)
    a = ap.parse_args()
    failures = []

    p, gci = study.observed_order([1.0, 2.0, 4.0], [1.5, 3.0, 9.0])
    check(abs(p - 2.0) < 1e-12 and abs(gci - 1.25 / 3.0) < 1e-12, f"order {p}, GCI {gci} (2, 0.41667)", failures)
    h = [1.0, 1.5, 3.0]
    p, _ = study.observed_order(h, [1 + 0.5 * x * x for x in h])
    check(abs(p - 2.0) < 1e-9, f"order {p} with a non-constant ratio (2)", failures)

    # convergence_figures(): p = 1 + t on [0, 2] (dt = 0.001): peak 3, impulse 4 Pa s (exact for
    # the trapezoid rule on a linear history), per-period maxima 1.999 and 2.999 (period 1 s)
    tl = np.linspace(0.0, 2.0, 2001)
    cf = study.convergence_figures(("pressure", tl, 1.0 + tl), 1.0)
    check(abs(cf["peak"] - 3.0) < 1e-12 and abs(cf["impulse"] - 4.0) < 1e-9 and abs(cf["impacts"] - 2.499) < 1e-9,
          f"convergence figures {cf} (peak 3, impacts 2.499, impulse 4)", failures)

    t = np.arange(0.0, 3.0, 0.001)
    spikes = lambda shift, scale: np.where(np.isclose((t - shift) % 1.0, 0.3, atol=1e-9),  # noqa: E731
                                           scale * (1.0 + 0.5 * np.floor(t)), 0.0)
    e = study.errors({"P": ("pressure", t, spikes(0.01, 1.1))}, {"P": ("pressure", t, spikes(0.0, 1.0))}, 1.0)
    # the same with no impact in the first period: that period counts in no impact figure
    late = lambda x: np.where(t >= 1.0, x, 0.0)  # noqa: E731
    e2 = study.errors({"P": ("pressure", t, late(spikes(0.01, 1.1)))}, {"P": ("pressure", t, late(spikes(0.0, 1.0)))}, 1.0)
    check(abs(e2["P.impacts"] - 0.1) < 1e-12 and abs(e2["P.impact_time_s"] - 0.01) < 1e-9
          and abs(e2["P.period_impulse"] - 0.1) < 1e-9,
          f"without a first impact: impacts {e2['P.impacts']:.6g}, timing {e2['P.impact_time_s']:.6g} s, "
          f"period impulse {e2['P.period_impulse']:.6g} (0.1, 0.01, 0.1)", failures)
    check(abs(e["P.period_impulse"] - 0.1) < 1e-9, f"period impulse {e['P.period_impulse']:.6g} (0.1)", failures)
    check(abs(e["P.impulse"] - 0.1) < 1e-9, f"impulse {e['P.impulse']:.6g} (0.1: the same spikes 10 % higher)", failures)
    check(abs(e["P.impacts"] - 0.1) < 1e-12 and abs(e["P.impact_time_s"] - 0.01) < 1e-9,
          f"impacts {e['P.impacts']:.6g} (0.1), impact timing {e['P.impact_time_s']:.6g} s (0.01)", failures)

    out = a.work / "study"
    cmd = ["/usr/bin/python3", str(ROOT / "post" / "study.py"), str(ROOT / "cases" / "roof-beam-step"),
           "--vary", "time.dt=1e-4,2e-4", "--set", "time.end=0.2", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0, f"study exits 0 ({r.stdout.strip()[-300:]} {r.stderr[-300:]})", failures)
    rows = list(csv.DictReader(open(out / "study.csv")))
    check(len(rows) == 2, f"{len(rows)} rows in study.csv (2)", failures)
    ref = next(row for row in rows if row["time.dt"] == "1e-4")
    other = next(row for row in rows if row["time.dt"] == "2e-4")
    check(float(ref["S2.amplitude"]) == 0.0 and float(ref["S2.frequency"]) == 0.0,
          "the reference's own errors are 0", failures)

    def s2(run):
        with h5py.File(out / "runs" / run / "structure.h5") as f:
            return f["/probes/S2/time"][()], f["/probes/S2/displacement"][()]
    tr, dr = s2("time.dt=1e-4")
    t, d = s2("time.dt=2e-4")
    m = (tr >= max(t[0], tr[0])) & (tr <= min(t[-1], tr[-1]))
    expect = (np.abs(np.interp(tr[m], t, d)).max() - np.abs(dr[m]).max()) / np.abs(dr[m]).max()
    got = float(other["S2.amplitude"])
    check(abs(got - expect) <= 1e-12 * max(1.0, abs(expect)) and expect != 0.0,
          f"S2 amplitude error {got:.6e} = independent {expect:.6e}", failures)
    png = (out / "pareto.png").read_bytes()[:8]
    check((out / "histories.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", "histories.png written", failures)
    check(png == b"\x89PNG\r\n\x1a\n" and (out / "study.md").stat().st_size > 0, "pareto.png and study.md written",
          failures)
    stamp = os.path.getmtime(out / "runs" / "time.dt=2e-4" / "summary.json")
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0 and r.stdout.count("kept from before") == 2 and
          os.path.getmtime(out / "runs" / "time.dt=2e-4" / "summary.json") == stamp,
          "a second invocation keeps both runs", failures)

    oat = a.work / "study-oat"
    cmd = ["/usr/bin/python3", str(ROOT / "post" / "study.py"), str(ROOT / "cases" / "roof-beam-step"),
           "--vary", "time.dt=1e-4,2e-4", "--one-at-a-time", "--add", "structure.solver=modal", "structure.modes=5",
           "--set", "time.end=0.2", "--out", str(oat)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0, f"one-at-a-time study exits 0 ({r.stdout.strip()[-300:]} {r.stderr[-300:]})", failures)
    rows = {row["variant"]: row for row in csv.DictReader(open(oat / "study.csv"))}
    names = {"base", "time.dt=2e-4", "structure.solver=modal,structure.modes=5"}
    check(set(rows) == names, f"variants {sorted(rows)} ({sorted(names)})", failures)

    def s2_of(run):
        with h5py.File(oat / "runs" / run / "structure.h5") as f:
            return f["/probes/S2/time"][()], f["/probes/S2/displacement"][()]
    if set(rows) == names:
        tr, dr = s2_of("base")
        t, d = s2_of("structure.solver=modal,structure.modes=5")
        m = (tr >= max(t[0], tr[0])) & (tr <= min(t[-1], tr[-1]))
        expect = (np.abs(np.interp(tr[m], t, d)).max() - np.abs(dr[m]).max()) / np.abs(dr[m]).max()
        got = float(rows["structure.solver=modal,structure.modes=5"]["S2.amplitude"])
        check(abs(got - expect) <= 1e-12 * max(1.0, abs(expect)) and expect != 0.0,
              f"modal 5 modes S2 amplitude error {got:.6e} = independent {expect:.6e}", failures)
    # --report-only: a variant not run (dt = 5e-5, the "finest" reference) is listed as such and
    # not run; the errors are against the base meanwhile
    r = subprocess.run(cmd[:4] + ["time.dt=1e-4,2e-4,5e-5"] + cmd[5:] + ["--report-only"], capture_output=True, text=True)
    rows = {row["variant"]: row for row in csv.DictReader(open(oat / "study.csv"))}
    check(r.returncode == 0 and rows.get("time.dt=5e-5", {}).get("status") == "not run yet"
          and not (oat / "runs" / "time.dt=5e-5").exists() and "errors against the base" in r.stdout
          and float(rows["base"]["S2.amplitude"]) == 0.0,
          f"--report-only lists the run not made and runs nothing (exit {r.returncode}; {r.stderr.strip()[-300:]})", failures)
    r = subprocess.run(["/usr/bin/python3", str(ROOT / "post" / "study.py"), str(ROOT / "cases" / "roof-beam-step"),
                        "--vary", "time.dt=1e-4,2e-4", "--add", "structure.solver=modal", "--out", str(oat / "x")],
                       capture_output=True, text=True)
    check(r.returncode != 0 and "--add needs --one-at-a-time" in r.stderr, f"--add alone refused ({r.stderr.strip()})",
          failures)
    resume_study(a.work / "study-resume", failures)
    return 1 if failures else 0


def resume_study(out, failures):
    """A study run killed after its first checkpoint continues from it the next time."""
    def cmd(interval):
        return ["/usr/bin/python3", str(ROOT / "post" / "study.py"), str(ROOT / "cases" / "elastic-tank-hydrostatic"),
                "--vary", "coupling.k=1", "--set", "time.end=0.1", "--set", "time.output_interval=0.01",
                "--set", f"time.checkpoint_interval={interval}", "--set", "fluid.threads=1", "--out", str(out)]
    run = out / "runs" / "coupling.k=1"
    shutil.rmtree(out, ignore_errors=True)  # a fresh study: a run kept from an earlier test run would not be killed
    p = subprocess.Popen(cmd(0.02), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while not (run / "checkpoint" / "latest").exists() and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    first = p.poll() is None and (run / "checkpoint" / "latest").exists()
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:  # it finished before a checkpoint was seen: "first" is False
        pass
    p.wait()
    time.sleep(0.5)  # the participants are in the same session: gone with it
    check(first and not (run / "study-run.json").exists(), "the first invocation killed after a checkpoint", failures)
    r = subprocess.run(cmd(0.02), capture_output=True, text=True)
    log = (out / "runs" / "coupling.k=1.log").read_text()
    rec = json.loads((run / "study-run.json").read_text()) if (run / "study-run.json").exists() else {}
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    this_launch = summary.get("figures", {}).get("wall_time_this_launch_s", float("inf"))
    check(r.returncode == 0 and "resuming at window" in log and (rec.get("resumed_at_window") or 0) > 0,
          f"the second invocation resumes the run (at window {rec.get('resumed_at_window')})", failures)
    check(rec.get("wall_time_s", 0.0) > this_launch,
          f"its wall time {rec.get('wall_time_s')} s is the launches' sum (> this launch's {this_launch} s)", failures)
    r = subprocess.run(cmd(0.05), capture_output=True, text=True)
    check(r.returncode == 0 and "kept from before" in r.stdout,
          "another time.checkpoint_interval keeps the run", failures)
    # --cost-sample: copies continued from the last checkpoint (0.08 s) to 0.1 + 0.02 s, twice;
    # the run itself stays as it was, the sample is kept for the next call
    before = (run / "summary.json").read_text()
    r = subprocess.run(cmd(0.02) + ["--cost-sample", "0.02", "--repeat", "2"], capture_output=True, text=True)
    sample = json.loads((run / "cost-sample.json").read_text()) if (run / "cost-sample.json").exists() else {}
    rows = list(csv.DictReader(open(out / "study.csv"))) if (out / "study.csv").exists() else [{}]
    walls = sample.get("wall_per_simulated_s", [])
    check(r.returncode == 0 and len(walls) == 2 and all(w > 0 for w in walls)
          and abs(float(rows[0].get("sample_wall_per_simulated_s") or 0) - float(np.median(walls))) < 1e-9,
          f"--cost-sample: {walls} s wall per simulated s, the row's median "
          f"{rows[0].get('sample_wall_per_simulated_s')} ({r.stderr.strip()[-300:]})", failures)
    check((run / "summary.json").read_text() == before and not (out / "runs" / ".cost-sample").exists(),
          "the sampled run is left as it was, its copies removed", failures)
    stamp = os.path.getmtime(run / "cost-sample.json")
    r = subprocess.run(cmd(0.02) + ["--cost-sample", "0.02", "--repeat", "2"], capture_output=True, text=True)
    check(r.returncode == 0 and os.path.getmtime(run / "cost-sample.json") == stamp,
          "a second --cost-sample keeps the sample", failures)


if __name__ == "__main__":
    sys.exit(main())
