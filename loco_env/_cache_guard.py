"""Stale numba caches: numba re-validates a cached function only against its *own* source
file, yet a compiled function inlines the functions it calls (the task step inlines the kernel,
the kernel the contact law and the layout's slot constants).  This guard keeps one fingerprint of
every source file of the package; when it changes, it deletes the package's numba caches before
anything is compiled or loaded, so an edit of ``kernel.py`` can never leave a stale task step
running (DEVELOPERS.md, "Stale numba caches").  Read-only installs are left alone.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
STAMP = PACKAGE / "__pycache__" / "numba_sources.sha256"


def fingerprint(root: Path = PACKAGE) -> str:
    """SHA-256 over the package's Python sources (paths and contents), tools excluded."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        if rel.parts[0] == "tools":
            continue
        h.update(str(rel).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def clear_stale_caches(root: Path = PACKAGE, stamp: Path | None = None) -> bool:
    """Delete every numba cache file under ``root`` if the sources changed since the last call;
    returns True when caches were cleared."""
    stamp = stamp or root / "__pycache__" / STAMP.name
    try:
        now = fingerprint(root)
        if stamp.is_file() and stamp.read_text().strip() == now:
            return False
        for pattern in ("*.nbi", "*.nbc"):
            for f in root.rglob(pattern):
                f.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        tmp = stamp.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(now + "\n")
        os.replace(tmp, stamp)
        return True
    except OSError:  # read-only install or a race with another process: numba's own checks remain
        return False
