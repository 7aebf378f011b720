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
- the paper's rigid tank rolled at l0 = 0.01 m for 0.6 s passes every check, the wall work's
  agreement with the fluid's angular-momentum balance among them; a copy whose wall_work is
  scaled by 1.2 fails that check.
- --plot draws the checks' histories: for each of the three runs a PNG is written.
- the density check can fail: copies of the short dam break's fluid.h5 with its fluid, in the
  snapshot at t = 0.05 s (the column still standing), squeezed by 0.92 about its centroid (n ~ 1/0.92^2 = 1.18 n0 > 1.15) or spread
  by 1.12 (n ~ 0.80 n0 for the whole bulk, where at most 0.1 % may be below 0.85) fail it; the
  untouched run passes it (above).
"""

import argparse
import shutil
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


def stability(out, *extra):
    return subprocess.run(["/usr/bin/python3", str(ROOT / "post" / "stability.py"), str(out), *extra],
                          capture_output=True, text=True)


def wall_work_can_fail(run_dir, out, failures):
    """A copy of a passing roll whose wall work is 20 % too large."""
    import h5py
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(run_dir, out)
    with h5py.File(out / "fluid.h5", "r+") as f:
        w = f["probes/energy/wall_work"]
        w[...] = 1.2 * w[()]
    s = stability(out)
    line = next((ln for ln in s.stdout.splitlines() if "wall work" in ln), "no wall work line")
    check(s.returncode == 1 and line.startswith("FAIL wall work"), f"wall_work x 1.2: {line}", failures)


def density_can_fail(run_dir, work, failures):
    """Tampered copies of a passing run: the fluid squeezed or spread in its last snapshot."""
    import h5py
    import numpy as np
    for label, scale in (("squeezed", 0.92), ("spread", 1.12)):
        out = work / f"stability-dam-break-{label}"
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(run_dir, out)
        with h5py.File(out / "fluid.h5", "r+") as f:
            x = f["snapshots/positions"]
            k = int(np.argmin(abs(f["snapshots/time"][()] - 0.05)))  # the column still standing
            fl = f["snapshots/kind"][k].ravel() == 0
            xk = x[k]
            c = xk[fl, :2].mean(axis=0)
            xk[fl, :2] = c + scale * (xk[fl, :2] - c)
            x[k] = xk
        s = stability(out)
        line = next((ln for ln in s.stdout.splitlines() if "density" in ln), "no density line")
        check(s.returncode == 1 and line.startswith("FAIL density"),
              f"the fluid {label} by {scale}: {line}", failures)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True, type=Path)
    a = ap.parse_args()
    failures = []
    for case, sets in [("dam-break", ["fluid.l0=0.01", "time.end=0.5"]),
                       ("rubber-gate", ["time.end=0.06"]),
                       ("rigid-tank-roll", ["fluid.l0=0.01", "fluid.threads=1", "time.end=0.6",
                                            "time.output_interval=0.02"])]:
        out = a.work / f"stability-{case}"
        r = run(case, out, sets)
        check(r.returncode == 0, f"{case} completes ({r.stderr.strip()[-200:]})", failures)
        png = out / "stability.png"
        s = stability(out, "--plot", str(png))
        print(s.stdout, end="")
        check(s.returncode == 0, f"{case} passes post/stability.py", failures)
        check(png.is_file() and png.stat().st_size > 10_000, f"{case}: --plot wrote {png.name} "
              f"({png.stat().st_size if png.exists() else 0} B; {s.stderr.strip()[-200:]})", failures)

    density_can_fail(a.work / "stability-dam-break", a.work, failures)
    wall_work_can_fail(a.work / "stability-rigid-tank-roll", a.work / "stability-roll-work-1.2", failures)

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
