#!/usr/bin/python3
"""Short variants of `./fsi validate stability` (post/stability.py) for the CI suite.

    test_stability.py --work DIR      (uses the build in build/bin)

- dam break (cases/dam-break at l0 = 0.01 m, 0.5 s: the front hits the far wall and runs up it)
  and the rubber gate (cases/rubber-gate, implicit coupling, 0.06 s: the gate opens 30 mm): both
  complete and pass every check of post/stability.py.
- the checker can fail: a gate 11 times lighter than rubber (100 kg/m^3, added-mass ratio 158)
  with the paper's weak scheme, 0.1 s, is unstable: with the case's co-rotational beam it runs on
  while energy is made at the interface (measured 1.34 J/m by 0.1 s against 0.045 allowed; with
  the linear beam-fem it diverged at 0.057 s); post/stability.py, on what was written, fails it on
  the energy made at the interface (the gate's work on the water and the water's work on the
  gate both growing: the added-mass instability).
"""

import argparse
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BIN = ROOT / "build" / "bin"


def check(ok, what, failures):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def run(case, out, sets):
    cmd = [str(BIN / "fsi-coupler"), "launch", str(ROOT / "cases" / case), "--out", str(out)]
    for s in sets:
        cmd += ["--set", s]
    return subprocess.run(cmd, capture_output=True, text=True)


def stability(out):
    return subprocess.run(["/usr/bin/python3", str(ROOT / "post" / "stability.py"), str(out)],
                          capture_output=True, text=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True, type=Path)
    a = ap.parse_args()
    failures = []
    for case, sets in [("dam-break", ["fluid.l0=0.01", "time.end=0.5"]),
                       ("rubber-gate", ["time.end=0.06"])]:
        out = a.work / f"stability-{case}"
        r = run(case, out, sets)
        check(r.returncode == 0, f"{case} completes ({r.stderr.strip()[-200:]})", failures)
        s = stability(out)
        print(s.stdout, end="")
        check(s.returncode == 0, f"{case} passes post/stability.py", failures)

    out = a.work / "stability-light-gate-weak"
    r = run("rubber-gate", out, ["coupling.scheme=weak", "beam.0.density=100", "time.end=0.1"])
    # with the co-rotational beam the run completes (measured: 1.34 J/m made by 0.1 s); with the
    # linear one it diverged at 0.057 s: either way the checker must fail it
    print(f"light gate, weak scheme: exit {r.returncode}")
    s = stability(out)
    print(s.stdout, end="")
    check(s.returncode == 1 and "FAIL interface energy" in s.stdout,
          "post/stability.py fails it on the energy made at the interface", failures)
    print(f"{len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
