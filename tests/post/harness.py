"""What the post tests share: check() prints "ok" or "FAIL" with what was checked and remembers
the failures; exit_code() reports them (post/ is put on the import path for the tests)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent.parent / "post"))

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def exit_code():
    print(f"{len(failures)} failed")
    return 1 if failures else 0
