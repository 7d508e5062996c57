"""``KEY=VALUE`` lists of the command lines (``train.py --params`` / ``--env-kwargs``,
``python -m agents.distill -p``, ``agents.rllib``): one parser, below the modules that use it."""
from __future__ import annotations

from typing import Any

import yaml


def parse_kv(items: list[str] | None, what: str) -> dict[str, Any]:
    """``["a=1", "b=[64, 64]"]`` -> ``{"a": 1, "b": [64, 64]}`` (values parsed as YAML)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"{what}: expected key=value, got {item!r}")
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):  # YAML 1.1 reads "1e-4" (no dot) as a string: take it as the number
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out[key.strip()] = parsed
    return out
