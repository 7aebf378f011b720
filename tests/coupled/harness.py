"""What the coupled integration scripts share: their command line (--bin, --cases, --work)."""
import argparse
from pathlib import Path


def parse_args(doc=None, extra=None):
    """--bin BUILD/bin --cases CASES_DIR --work DIR (made if missing); extra(ap) adds options."""
    ap = argparse.ArgumentParser(description=doc)
    ap.add_argument("--bin", required=True, type=Path, help="folder of fsi-coupler, fsi-fluid, fsi-structure")
    ap.add_argument("--cases", required=True, type=Path, help="the repository's cases/")
    ap.add_argument("--work", required=True, type=Path, help="scratch folder of the runs")
    if extra:
        extra(ap)
    a = ap.parse_args()
    a.work.mkdir(parents=True, exist_ok=True)
    return a
