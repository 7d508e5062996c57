"""Rewrite ``agents/zoo/SHA256SUMS``, the SHA-256 of every shipped agent's pickles (a distilled
student's weights and metadata) that
``agents.load`` verifies (run it after copying a newly trained agent into ``agents/zoo/``).

    python -m agents.checksums            # write
    python -m agents.checksums --check    # verify, exit 1 on a mismatch
"""
from __future__ import annotations

import argparse
import sys

from . import CHECKSUMS, DISTILLED_FILES, SHIPPED_FILES, ZOO, available, sha256, shipped_checksums


def agent_files(name: str) -> tuple[str, ...]:
    """The verified files of shipped agent ``name``: a PPO agent's pickles or a distilled student's files."""
    return DISTILLED_FILES if (ZOO / name / "student.pt").is_file() else SHIPPED_FILES


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="verify instead of writing")
    args = ap.parse_args(argv)
    current = {f"{a}/{f}": sha256(ZOO / a / f) for a in available() for f in agent_files(a)}
    if args.check:
        listed = shipped_checksums()
        bad = sorted(k for k in current if listed.get(k) != current[k])
        for k in bad:
            print(f"mismatch or unlisted: {k}")
        return 1 if bad else 0
    CHECKSUMS.write_text("".join(f"{d}  {k}\n" for k, d in sorted(current.items())))
    print(f"wrote {CHECKSUMS} ({len(current)} files)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
