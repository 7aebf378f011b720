#!/usr/bin/python3
"""Plots of one run: every probe's time history and amplitude spectrum, and mode shapes.

Usage: /usr/bin/python3 post/plot.py RESULTS_DIR   (what `./fsi plot RESULTS_DIR` runs)

Reads every *.h5 in RESULTS_DIR written by fsi-fluid / fsi-structure / fsi-coupler:
  /probes/<name>/time, /probes/<name>/<quantity>  (attribute "unit")
  /modes/frequencies [Hz], /modes/shapes [modes, 3*nodes], /mesh/nodes [nodes, 2]
Writes PNGs into RESULTS_DIR/plots/.
"""
import glob
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def unit_of(ds):
    u = ds.attrs.get("unit", b"")
    return u.decode() if isinstance(u, bytes) else str(u)


def amplitude_spectrum(t, y):
    """One-sided amplitude spectrum of a uniformly sampled signal (mean removed, Hann window)."""
    if len(t) < 8:
        return None, None
    dt = float(np.median(np.diff(t)))
    if dt <= 0:
        return None, None
    tu = np.arange(t[0], t[-1], dt)
    yu = np.interp(tu, t, y)
    yu = yu - yu.mean()
    w = np.hanning(len(yu))
    nfft = 8 * len(yu)  # zero padding: interpolates the spectrum between the 1/T bins
    spec = np.abs(np.fft.rfft(yu * w, nfft)) * 2.0 / w.sum()
    f = np.fft.rfftfreq(nfft, dt)
    return f, spec


def plot_probes(h5path, outdir, case_name):
    made = []
    with h5py.File(h5path, "r") as f:
        if "probes" not in f:
            return made
        for name, g in f["probes"].items():
            if name == "passes":  # the implicit scheme's every pass: not a time series
                made += plot_passes(g, outdir, case_name)
                continue
            t = g["time"][()]
            for q, ds in g.items():
                if q == "time":
                    continue
                y = ds[()]
                if len(t) == 0:
                    continue
                unit = unit_of(ds)
                fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5))
                a1.plot(t, y, lw=0.8)
                a1.set_xlabel("t [s]")
                a1.set_ylabel(f"{q} [{unit}]")
                a1.set_title(f"{case_name}: probe {name}, {q}")
                a1.grid(alpha=0.3)
                fr, sp = amplitude_spectrum(t, y)
                if fr is not None:
                    a2.plot(fr, sp, lw=0.8)
                    fmax = fr[-1]
                    peak = fr[1:][np.argmax(sp[1:])] if len(sp) > 1 else 0.0
                    a2.set_xlim(0, min(fmax, max(5 * peak, 1.0)) if peak > 0 else fmax)
                    a2.set_title(f"amplitude spectrum (peak {peak:.3f} Hz)")
                a2.set_xlabel("f [Hz]")
                a2.set_ylabel(f"|{q}| [{unit}]")
                a2.grid(alpha=0.3)
                fig.tight_layout()
                png = os.path.join(outdir, f"probe-{name}-{q}.png")
                fig.savefig(png, dpi=110)
                plt.close(fig)
                made.append(png)
    return made


def plot_passes(g, outdir, case_name):
    """coupling.h5 /probes/passes (implicit scheme): every window's residual against its pass
    number, the windows' pass counts, and how many passes found no load on the interface."""
    window, npass, res = (g[q][()] for q in ("window", "pass", "residual"))
    pmax = g["pressure_max"][()]
    if len(window) == 0:
        return []
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.2))
    starts = np.flatnonzero(np.diff(window, prepend=np.nan) != 0)
    ends = np.append(starts[1:], len(window))
    step = max(1, len(starts) // 300)  # at most ~300 windows drawn
    # Shown within [1e-12, 1e2]: an exact fixed point has residual 0, and an answer of exactly
    # zero (unloaded beams at rest) makes the relative residual |y| / 0 huge.
    shown = np.clip(res, 1e-12, 1e2)
    for a, b in list(zip(starts, ends))[::step]:
        a1.semilogy(npass[a:b], shown[a:b], lw=0.4, alpha=0.4, color="tab:blue")
    flat = pmax == 0
    a1.semilogy(npass[flat], shown[flat], "r.", ms=2,
                label=f"no load on the interface ({flat.sum()} of {len(flat)} passes)")
    a1.set_ylim(5e-13, 2e2)
    a1.set(xlabel="pass within the window", ylabel="relative residual (clipped to [1e-12, 1e2])",
           title=f"{case_name}: residual per pass ({len(starts[::step])} of {len(starts)} windows)")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    counts = ends - starts
    a2.hist(counts, bins=np.arange(0.5, counts.max() + 1.5), color="tab:blue")
    a2.set(xlabel="passes per window", ylabel="windows",
           title=f"passes per window: mean {counts.mean():.2f}, median {np.median(counts):.0f}, max {counts.max()}")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    png = os.path.join(outdir, "coupling-passes.png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return [png]


def plot_modes(h5path, outdir, case_name):
    with h5py.File(h5path, "r") as f:
        if "modes" not in f or "mesh" not in f:
            return []
        freqs = f["modes/frequencies"][()]
        shapes = f["modes/shapes"][()]
        nodes = f["mesh/nodes"][()]
        elements = f["mesh/elements"][()].astype(int) if "mesh/elements" in f else None
    n = min(len(freqs), 6)
    if n == 0:
        return []
    span = max(np.ptp(nodes[:, 0]), np.ptp(nodes[:, 1]), 1e-9)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.8 * n + 0.6), squeeze=False)
    for i in range(n):
        ax = axes[i, 0]
        d = shapes[i].reshape(-1, 3)[:, :2]
        scale = 0.1 * span / max(np.abs(d).max(), 1e-30)
        segs = elements if elements is not None else [(j, j + 1) for j in range(len(nodes) - 1)]
        for a, b in segs:
            ax.plot(nodes[[a, b], 0], nodes[[a, b], 1], color="0.75", lw=0.8)
            p = nodes + scale * d
            ax.plot(p[[a, b], 0], p[[a, b], 1], color="C0", lw=1.4)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"mode {i + 1}: {freqs[i]:.4g} Hz", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"{case_name}: mode shapes (scaled)")
    fig.tight_layout()
    png = os.path.join(outdir, "modes.png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return [png]


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot.py RESULTS_DIR")
    res = sys.argv[1]
    if not os.path.isdir(res):
        sys.exit(f"plot.py: {res} is not a results folder")
    case_name = os.path.basename(os.path.normpath(res))
    summary = os.path.join(res, "summary.json")
    if os.path.exists(summary):
        with open(summary) as fh:
            case_name = json.load(fh).get("case", case_name)
    outdir = os.path.join(res, "plots")
    os.makedirs(outdir, exist_ok=True)
    made = []
    for h5path in sorted(glob.glob(os.path.join(res, "*.h5"))):
        try:
            made += plot_probes(h5path, outdir, case_name)
            made += plot_modes(h5path, outdir, case_name)
        except OSError as e:
            print(f"plot.py: cannot read {h5path}: {e}", file=sys.stderr)
    for m in made:
        print(f"[plot] {m}")
    if not made:
        print(f"[plot] nothing to plot in {res}")


if __name__ == "__main__":
    main()
