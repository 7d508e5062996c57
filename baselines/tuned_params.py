"""Where the baselines' tuned parameters live and how they are read (``baselines/tuned/``): the part of
the tuner (``baselines/tune.py``) that ``baselines.make`` needs, so the two import in one direction."""
from __future__ import annotations

import json
from pathlib import Path

TUNED_DIR = Path(__file__).with_name("tuned")
# None: tuned on the v0 evaluation suite (tuned/NAME.json); "v1" / "v2": on that suite's tuning seeds (tuned/v1/, tuned/v2/)
TUNINGS = (None, "v1", "v2")
EARLIER = {"v1": None, "v2": "v1"}  # the tuned set a suite's search starts from


def tuned_path(name: str, tuning: str | None = None) -> Path:
    """Where the parameters of ``name`` tuned on ``tuning``'s suite live."""
    if tuning not in TUNINGS:
        raise ValueError(f"unknown tuning {tuning!r}; valid: {list(TUNINGS)}")
    return (TUNED_DIR if tuning is None else TUNED_DIR / tuning) / f"{name}.json"


def load_tuned(name: str, tuning: str | None = None) -> dict:
    """The tuned parameters of ``name`` (empty when none are shipped)."""
    path = tuned_path(name, tuning)
    return json.loads(path.read_text())["params"] if path.exists() else {}
