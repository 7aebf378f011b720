#!/usr/bin/python3
"""Coupled-run checks with the FAKE fluid (fake_fluid.py) against the real fsi-coupler.

    check_coupled.py --bin BUILD/bin [--work DIR] CHECK...

CHECK is one or more of
  static         fsi-structure, damped lateral wall under the fake hydrostatic load: the S1
                 midspan deflection at the end is the analytic static value (within 0.2 %)
  python-vs-cpp  python_structure.py and fsi-structure on the same scene (undamped, and a
                 four-beam scene with k = 5, Rayleigh damping, clamped/free ends, width 0.5):
                 the midspan responses (final and time-mean) agree within 1e-6 relative
  mismatch       FAKE_FLUID_OFFSET = 0.05 m: the coupler refuses the handshake (exit 1, "interface
                 mismatch" in summary.json) and both participants exit non-zero
  concurrent     two coupled runs at once on this machine (each coupler binds its own ephemeral
                 loopback port): both complete with the same result
  hang           fsi-structure stopped with SIGSTOP mid-run (coupling.timeout = 2 s): declared
                 dead after the timeout, everything stops within 5 s more, summary.json says so
  silent         a structure that never connects (silent_participant.py): clear error after the
                 timeout, nothing left running
  nan            FAKE_FLUID_NAN_WINDOW = 5: the coupler rejects the NaN pressure on receipt,
                 naming the message, the field and the window
  unwritable     --out under a regular file: refused before any process starts
  full           --out on a full disk (a filled 64 KiB tmpfs; needs root): refused likewise
  kill           a participant (fsi-structure, then the fluid) killed with SIGKILL mid-run: the
                 coupler and the other participant stop within 5 s, the exit code is non-zero,
                 summary.json names the killed process, and every HDF5 file written reads cleanly

fsi-coupler starts `<its own folder>/fsi-fluid` as the fluid, so this script makes a private
bin folder in --work with copies of fsi-coupler and fsi-structure and fsi-fluid -> fake_fluid.py
(a symlink to the coupler would not do: it finds its folder through /proc/self/exe).
Every run has a 120 s timeout. Needs /usr/bin/python3 with python3-zmq, -numpy, -h5py.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
PY_STRUCTURE = HERE / "python_structure.py"

WALL = """
name = "fake-wall"
description = "Lateral wall under the FAKE fluid's hydrostatic pressure"
[time]
end = {end}
dt = 1e-4
[[fluid_block]]
min = [-0.45, 0.0]
max = [0.45, 0.356]
[[beam]]
name = "left"
start = [-0.45, 0.0]
end = [-0.45, 0.508]
thickness = 0.004
youngs_modulus = 40e9
density = 1800.0
elements = 126
support_start = "pinned"
support_end = "pinned"
fluid_side = "right"
[structure]
rayleigh_alpha1 = {alpha1}
{command}
[coupling]
k = 1
[[probe]]
name = "left"
kind = "displacement"
beam = "left"
"""

MULTI = """
name = "fake-multi"
[time]
end = 0.05
dt = 1e-4
[fluid]
l0 = 0.005
density = 1000.0
[[fluid_block]]
min = [-0.45, 0.0]
max = [0.45, 0.3]
[[beam]]
name = "left"
start = [-0.45, 0.0]
end = [-0.45, 0.508]
thickness = 0.004
youngs_modulus = 40e9
density = 1800.0
elements = 40
fluid_side = "right"
[[beam]]
name = "bottom"
start = [-0.44, 0.0]
end = [0.44, 0.0]
thickness = 0.02
width = 0.5
youngs_modulus = 70e9
density = 2700.0
elements = 30
support_start = "clamped"
support_end = "pinned"
[[beam]]
name = "chamfer"
start = [0.45, 0.1]
end = [0.3, 0.4]
thickness = 0.006
youngs_modulus = 40e9
density = 1800.0
elements = 25
support_start = "clamped"
support_end = "clamped"
fluid_side = "right"
[[beam]]
name = "baffle"
start = [0.0, 0.01]
end = [0.0, 0.25]
thickness = 0.005
youngs_modulus = 40e9
density = 1800.0
elements = 20
support_start = "clamped"
support_end = "free"
[structure]
rayleigh_alpha1 = 5.0
rayleigh_alpha2 = 2e-5
{command}
[coupling]
k = 5
""" + "".join(f'[[probe]]\nname = "{b}"\nkind = "displacement"\nbeam = "{b}"\n'
              for b in ("left", "bottom", "chamfer", "baffle"))


def static_midspan_deflection():
    """Pinned-pinned wall L = 0.508 m, EI = 40e9 * 0.004^3 / 12, hydrostatic load
    998 * 9.81 * (0.356 - y) over 0 <= y <= 0.356: w(L/2) = integral of the point-load
    deflection G(L/2, y) q(y) dy (exact Gauss quadrature on the polynomial pieces)."""
    L, a, ei, rg = 0.508, 0.356, 40e9 * 0.004**3 / 12, 998.0 * 9.81
    x = L / 2

    def g(xi):
        b = L - xi
        return np.where(x <= xi, b * x * (L * L - b * b - x * x),
                        xi * (L - x) * (L * L - xi * xi - (L - x)**2)) / (6 * L * ei)

    t, w = np.polynomial.legendre.leggauss(10)
    total = 0.0
    for lo, hi in ((0.0, min(x, a)), (min(x, a), a)):
        xi = 0.5 * (hi - lo) * t + 0.5 * (hi + lo)
        total += 0.5 * (hi - lo) * np.sum(w * g(xi) * rg * (a - xi))
    return total


class Runner:
    def __init__(self, bin_dir: Path, work: Path):
        self.work = work
        self.bin = work / "bin"
        self.bin.mkdir(parents=True, exist_ok=True)
        for exe in ("fsi-coupler", "fsi-structure"):
            shutil.copy2(bin_dir / exe, self.bin / exe)
        fluid = self.bin / "fsi-fluid"
        if fluid.is_symlink() or fluid.exists():
            fluid.unlink()
        fluid.symlink_to(HERE / "fake_fluid.py")

    def run(self, name, text, python=False, env=None):
        case = self.work / name
        case.mkdir(parents=True, exist_ok=True)
        command = f'command = "{PY_STRUCTURE}"' if python else ""
        (case / "case.toml").write_text(text.replace("{command}", command))
        out = self.work / f"out-{name}"
        shutil.rmtree(out, ignore_errors=True)
        p = subprocess.run([str(self.bin / "fsi-coupler"), "launch", str(case / "case.toml"),
                            "--out", str(out)], env={**os.environ, **(env or {})},
                           capture_output=True, text=True, timeout=120)
        summary = json.loads((out / "summary.json").read_text())
        return p, out, summary


def probes_cpp(out, names):
    with h5py.File(out / "structure.h5") as f:
        r = {}
        for n in names:
            t, d = f[f"/probes/{n}/time"][:], f[f"/probes/{n}/displacement"][:]
            d = d[t > 0]  # windows 1..N, like python_structure.json
            r[n] = (float(d[-1]), float(d.mean()))
        return r


def probes_py(out):
    beams = json.loads((out / "python_structure.json").read_text())["beams"]
    return {n: (b["midspan_outward_m"], b["midspan_outward_mean_m"]) for n, b in beams.items()}


def expect(ok, text, failures):
    print(("ok    " if ok else "FAIL  ") + text)
    if not ok:
        failures.append(text)


def completed(p, summary, failures, what):
    expect(p.returncode == 0 and summary.get("status") == "completed",
           f"{what}: run completed (exit {p.returncode}, status {summary.get('status')}, "
           f"error {summary.get('error', '')!r})", failures)
    if p.returncode != 0:
        print(p.stderr[-2000:])


def check_static(r, failures):
    exact = static_midspan_deflection()
    text = WALL.format(end=0.1, alpha1=300.0, command="{command}")
    p, out, s = r.run("static", text)
    completed(p, s, failures, "static")
    if p.returncode == 0:
        final = probes_cpp(out, ["left"])["left"][0]
        expect(abs(final / exact - 1) < 2e-3, f"static: midspan {final * 1e3:.5f} mm, analytic "
               f"{exact * 1e3:.5f} mm (rel {abs(final / exact - 1):.1e} < 2e-3)", failures)


def check_python_vs_cpp(r, failures):
    for name, text in (("wall", WALL.format(end=0.05, alpha1=0.0, command="{command}")),
                       ("multi", MULTI)):
        pc, oc, sc = r.run(f"{name}-cpp", text)
        pp, op, sp = r.run(f"{name}-py", text, python=True)
        completed(pc, sc, failures, f"{name} fsi-structure")
        completed(pp, sp, failures, f"{name} python_structure.py")
        if pc.returncode or pp.returncode:
            continue
        py = probes_py(op)
        cpp = probes_cpp(oc, list(py))
        for b in py:
            for i, q in enumerate(("final", "mean")):
                rel = abs(py[b][i] / cpp[b][i] - 1)
                expect(rel < 1e-6, f"{name} {b} {q}: python {py[b][i]:.9e} m, C++ "
                       f"{cpp[b][i]:.9e} m (rel {rel:.1e} < 1e-6)", failures)


def check_mismatch(r, failures):
    for python in (False, True):
        who = "python_structure.py" if python else "fsi-structure"
        p, out, s = r.run(f"mismatch-{'py' if python else 'cpp'}",
                          WALL.format(end=0.01, alpha1=0.0, command="{command}"), python=python,
                          env={"FAKE_FLUID_OFFSET": "0.05"})
        err = s.get("error", "")
        expect(p.returncode == 1 and s.get("status") == "failed" and "interface mismatch" in err,
               f"mismatch ({who}): refused (exit {p.returncode}, error {err[:70]!r}...)",
               failures)
        expect("fsi-fluid: exit 0" not in err and f"{who}: exit 0" not in err
               and "running" not in err, f"mismatch ({who}): both participants exited non-zero "
               f"({err[err.find('fsi-fluid:'):].rstrip(']')})", failures)


def pids_of(marker):
    """Process ids whose command line contains `marker` (scans /proc)."""
    pids = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{d}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if any(marker.encode() in c for c in cmd):
            pids.append((int(d), [c.decode(errors="replace") for c in cmd]))
    return pids


def start_and_find(r, name, text, victim, what, failures):
    """Starts the case `text` (folder `name`), waits until it is well into its run and returns
    (coupler, results folder, pid of the running `victim` or None, which fails `what`)."""
    import time
    case = r.work / name
    case.mkdir(parents=True, exist_ok=True)
    (case / "case.toml").write_text(text)
    out = r.work / f"out-{name}"
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.Popen([str(r.bin / "fsi-coupler"), "launch", str(case / "case.toml"), "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and not (out / "coupling.h5").exists():
        time.sleep(0.1)
    time.sleep(1.0)  # well into the run
    targets = [pid for pid, cmd in pids_of(str(out))
               if Path(cmd[0]).name == victim or (len(cmd) > 1 and Path(cmd[1]).name == victim)]
    expect(len(targets) == 1, f"{what}: found the running {victim} ({targets})", failures)
    if not targets:
        p.kill()
        return p, out, None
    return p, out, targets[0]


def check_kill(r, failures):
    import signal
    import time
    for victim in ("fsi-structure", "fsi-fluid"):
        coupler, out, pid = start_and_find(r, f"kill-{victim}", WALL.format(end=60.0, alpha1=0.0, command=""),
                                           victim, "kill", failures)
        if pid is None:
            continue
        os.kill(pid, signal.SIGKILL)
        s = wait_for_exit(coupler, out, time.time(), failures, f"kill {victim}", 5.0)
        expect(s.get("status") == "failed" and victim in s.get("error", "") and
               "killed by signal 9" in s.get("error", ""),
               f"kill {victim}: summary.json says {s.get('error', '')[:110]!r}", failures)
        readable(out, f"kill {victim}", failures)


def check_concurrent(r, failures):
    runs = []
    for i in range(2):
        case = r.work / f"concurrent-{i}"
        case.mkdir(parents=True, exist_ok=True)
        (case / "case.toml").write_text(WALL.format(end=0.05, alpha1=0.0, command=""))
        out = r.work / f"out-concurrent-{i}"
        shutil.rmtree(out, ignore_errors=True)
        runs.append((out, subprocess.Popen([str(r.bin / "fsi-coupler"), "launch",
                                            str(case / "case.toml"), "--out", str(out)],
                                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                           text=True)))
    endpoints = []
    for out, p in runs:
        text, _ = p.communicate(timeout=120)
        endpoints += [l.split()[-1] for l in text.splitlines() if l.startswith("[coupler] endpoint")]
        s = json.loads((out / "summary.json").read_text())
        completed(p, s, failures, f"concurrent {out.name}")
    expect(len(set(endpoints)) == 2, f"concurrent: two distinct endpoints {endpoints}", failures)
    if all(p.returncode == 0 for _, p in runs):
        a, b = (probes_cpp(out, ["left"])["left"] for out, _ in runs)
        expect(a == b, f"concurrent: identical S1 histories ({a[0]:.9e} m both)", failures)


def wait_for_exit(p, out, t0, failures, what, limit):
    try:
        p.wait(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
    import time
    took = time.time() - t0
    time.sleep(0.2)
    left = [pid for pid, _ in pids_of(str(out))]
    expect(p.returncode not in (0, None) and took < limit and not left,
           f"{what}: coupler exit {p.returncode} after {took:.2f} s (< {limit:g} s), processes left {left}",
           failures)
    return json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}


def readable(out, what, failures):
    for h5 in sorted(out.glob("*.h5")):
        try:
            with h5py.File(h5, "r") as f:
                n = sum(len(g["time"][()]) for g in f["probes"].values())
            expect(n > 0, f"{what}: {h5.name} reads cleanly ({n} samples)", failures)
        except Exception as e:  # noqa: BLE001 - any failure to read is the finding
            expect(False, f"{what}: {h5.name} unreadable: {e}", failures)


def check_hang(r, failures):
    """fsi-structure stopped (SIGSTOP) mid-run, coupling.timeout = 2 s: the coupler declares it
    dead after 2 s and everything stops within 5 s more; summary.json names it."""
    import signal
    import time
    text = WALL.format(end=60.0, alpha1=0.0, command="").replace("[coupling]\nk = 1", "[coupling]\nk = 1\ntimeout = 2.0")
    p, out, pid = start_and_find(r, "hang", text, "fsi-structure", "hang", failures)
    if pid is None:
        return
    os.kill(pid, signal.SIGSTOP)
    s = wait_for_exit(p, out, time.time(), failures, "hang fsi-structure", 2.0 + 5.0)
    err = s.get("error", "")
    expect(s.get("status") == "failed" and "fsi-structure did not answer for 2 s" in err,
           f"hang: summary.json says {err[:90]!r}", failures)
    readable(out, "hang", failures)


def check_silent(r, failures):
    """A structure that never connects (silent_participant.py, FAKE), coupling.timeout = 2 s."""
    import time
    text = WALL.format(end=1.0, alpha1=0.0, command=f'command = "{HERE / "silent_participant.py"}"').replace(
        "[coupling]\nk = 1", "[coupling]\nk = 1\ntimeout = 2.0")
    case = r.work / "silent"
    case.mkdir(parents=True, exist_ok=True)
    (case / "case.toml").write_text(text)
    out = r.work / "out-silent"
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.time()
    p = subprocess.Popen([str(r.bin / "fsi-coupler"), "launch", str(case / "case.toml"), "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    s = wait_for_exit(p, out, t0, failures, "silent participant", 2.0 + 5.0)
    err = s.get("error", "")
    expect("did not connect within 2 s (coupling.timeout)" in err, f"silent: summary.json says {err[:90]!r}",
           failures)


def check_nan(r, failures):
    """The FAKE fluid sends a NaN pressure in window 5: detected on receipt, named, run stopped."""
    p, out, s = r.run("nan", WALL.format(end=0.01, alpha1=0.0, command="{command}"),
                      env={"FAKE_FLUID_NAN_WINDOW": "5"})
    err = s.get("error", "")
    expect(p.returncode == 1 and "message FluidResult: field mean_pressure[" in err and "is not finite (nan)" in err
           and "window 5" in err, f"nan: exit {p.returncode}, summary.json says {err[:150]!r}", failures)
    readable(out, "nan", failures)


def check_unwritable(r, failures):
    """A results folder that cannot be created: refused before any process starts."""
    blocker = r.work / "a-file"
    blocker.write_text("not a folder\n")
    case = r.work / "unwritable"
    case.mkdir(parents=True, exist_ok=True)
    (case / "case.toml").write_text(WALL.format(end=0.01, alpha1=0.0, command=""))
    p = subprocess.run([str(r.bin / "fsi-coupler"), "launch", str(case / "case.toml"), "--out",
                        str(blocker / "out")], capture_output=True, text=True, timeout=60)
    expect(p.returncode != 0 and "cannot create results folder" in p.stderr and "endpoint" not in p.stdout,
           f"unwritable: exit {p.returncode}, {p.stderr.strip()[:120]!r}, no process started", failures)


def check_full(r, failures):
    """A full disk: a 64 KiB tmpfs filled to the last byte as the results folder's disk: refused
    before any process starts. Needs root and mount(2); exits 77 (ctest: skipped) otherwise."""
    mnt = r.work / "full-disk"
    mnt.mkdir(parents=True, exist_ok=True)
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)], capture_output=True, text=True)
    if m.returncode != 0:
        print(f"SKIP  full: cannot mount a tmpfs here ({m.stderr.strip()[:80]})")
        sys.exit(77)
    try:
        fd = os.open(mnt / "filler", os.O_WRONLY | os.O_CREAT)
        try:
            while os.write(fd, b"\0" * 4096) > 0:
                pass
        except OSError:  # ENOSPC: full to the last byte
            pass
        os.close(fd)
        case = r.work / "full"
        case.mkdir(parents=True, exist_ok=True)
        (case / "case.toml").write_text(WALL.format(end=0.01, alpha1=0.0, command=""))
        p = subprocess.run([str(r.bin / "fsi-coupler"), "launch", str(case / "case.toml"), "--out",
                            str(mnt / "out")], capture_output=True, text=True, timeout=60)
        expect(p.returncode != 0 and "is not writable (or the disk is full)" in p.stderr and "endpoint" not in p.stdout,
               f"full: exit {p.returncode}, {p.stderr.strip()[:110]!r}, no process started", failures)
    finally:
        subprocess.run(["umount", str(mnt)])


CHECKS = {"static": check_static, "kill": check_kill, "concurrent": check_concurrent, "python-vs-cpp": check_python_vs_cpp,
          "mismatch": check_mismatch, "hang": check_hang, "silent": check_silent, "nan": check_nan,
          "unwritable": check_unwritable, "full": check_full}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--bin", required=True, type=Path, help="folder of fsi-coupler, fsi-structure")
    ap.add_argument("--work", type=Path, help="scratch folder (default: a new temporary one)")
    ap.add_argument("checks", nargs="+", choices=sorted(CHECKS))
    a = ap.parse_args()
    work = a.work or Path(tempfile.mkdtemp(prefix="fsi-fake-"))
    r = Runner(a.bin.resolve(), work.resolve())
    failures = []
    for c in a.checks:
        CHECKS[c](r, failures)
    print(f"{len(failures)} failure(s); runs in {work}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
