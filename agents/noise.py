"""The benchmark's noise floor (issue 43): what a last-bit difference does to every published figure.

Another CPU or libm changes the last bits of the float64 arithmetic, and over an episode they grow
(slip onsets, controllers near a stability limit are chaotic), so a table regenerated on another
machine differs in some digits.  The floor measures that here, without a second machine:

    python -m agents.benchmark --noise-draws 3                        # + noise.csv, noise.md; tables rounded
    python -m agents.benchmark --noise-floor runs/benchmark/noise.csv # round to an earlier run's floor

``perturbation(scale, draw)`` is a ``loco_env.rollout`` ``after_reset`` hook: right after every reset it
multiplies each float64 entry of the physics state by (1 + scale·N(0, 1)), the normal draws seeded
by (``NOISE_SEED``, draw, the copy's episode seed), so every policy meets the same perturbed episode
and a draw replays bit for bit.  The benchmark reruns the same episodes for draws 1..K, computes
every table entry of every draw with the same functions (each published figure passes through a
``Figures``, which records it), and the spread of an entry is max − min over the unperturbed run and
the K draws (``measure``; ``robust``: 1.4826 × the median absolute deviation).  ``format_with_floor``
(one home for the rounding) shows a figure to the digits above its spread: the last digit shown is
the smallest power of ten ≥ the spread (never more digits than the table's own format).
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

DEFAULT_SCALE = 1e-12   # relative; ≈ 4500 ULP (two machines: ≤ 1.6e-11 after a golden episode, docs/testing.md)
NOISE_SEED = 43         # issue 43: the perturbations' seed, with the draw index and the episode seed
MAD_SCALE = 1.4826      # median absolute deviation → standard deviation of a normal
Key = tuple[str, str, str]  # (table, row, column)
NOISE_COLUMNS = ("table", "row", "column", "value", "shown", "spread", "robust", "K", "scale")


# -- the perturbation -------------------------------------------------------------------------------
def physics_state(env) -> np.ndarray:
    """The float64 state (copies, entries) of a ``LocoTractionVectorEnv`` or a single env (wrapped)."""
    physics = getattr(env, "physics", None) or env.unwrapped.physics
    return physics.X


def perturb_state(env, seeds: list[int], scale: float, draw: int) -> None:
    """Multiply every entry of copy i's state by (1 + scale·N(0, 1)), N seeded by (NOISE_SEED, draw,
    seeds[i]); zeros stay zero, scale 0 leaves the state bit for bit."""
    x = physics_state(env)
    if len(seeds) != x.shape[0]:
        raise ValueError(f"{len(seeds)} seeds for {x.shape[0]} copies")
    for i, s in enumerate(seeds):
        z = np.random.default_rng([NOISE_SEED, int(draw), int(s)]).standard_normal(x.shape[1])
        x[i] *= 1.0 + scale * z


def perturbation(scale: float = DEFAULT_SCALE, draw: int = 1) -> Callable[[Any, list[int]], None]:
    """``perturb_state`` as a ``loco_env.rollout`` ``after_reset`` hook (env, per-copy seeds)."""
    if not (math.isfinite(scale) and scale >= 0.0):
        raise ValueError(f"noise scale must be finite and >= 0, got {scale!r}")
    return lambda env, seeds: perturb_state(env, seeds, scale, draw)


# -- rounding to the floor --------------------------------------------------------------------------
def decimals_above(spread: float | None) -> int | None:
    """Decimals of the last digit above ``spread``: its unit 10⁻ᵈ is the smallest power of ten ≥ the
    spread (d < 0: tens, hundreds, ...); ``None`` for no spread (0, NaN, None: every digit reproduced)."""
    if spread is None or not math.isfinite(spread) or spread <= 0.0:
        return None
    return -math.ceil(math.log10(spread))


def digits_above(value: float, spread: float | None) -> float:
    """``value`` rounded to the digits above ``spread`` (``decimals_above``); unchanged without a
    spread, NaN when the spread is infinite (nothing reproduces)."""
    if spread is not None and math.isinf(spread):
        return float("nan")
    d = decimals_above(spread)
    return float(value) if d is None or not math.isfinite(value) else float(round(float(value), d))


def _format_decimals(fmt: str) -> int | None:
    m = re.fullmatch(r"\.(\d+)f", fmt)
    return int(m.group(1)) if m else None


def _fixed(value: float, d: int) -> str:
    text = f"{round(value, d):.{max(d, 0)}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text  # no "-0.0"


def format_with_floor(value: float, spread: float | None, fmt: str = ".3f", style: str = "round") -> str:
    """``value`` as the table shows it (``fmt``, e.g. ".3f"), cut to the digits above its ``spread``
    (never more decimals than ``fmt``).  ``style="round"``: the rounded figure (0.7003 with spread
    0.006 → "0.70"); ``"pm"``: value ± spread to the spread's first significant digit ("0.700 ± 0.006").
    No spread (None, NaN, 0) or a non-finite value: ``fmt`` as is; an infinite spread: "–"."""
    if style not in ("round", "pm"):
        raise ValueError(f"style={style!r}; valid: 'round', 'pm'")
    if not math.isfinite(value) or spread is None or math.isnan(spread) or spread == 0.0:
        return f"{value:{fmt}}"
    if math.isinf(spread):
        return "–"
    cap = _format_decimals(fmt)
    if style == "pm":
        d = -math.floor(math.log10(spread))
        d = d if cap is None else min(d, cap)
        shown = max(round(spread, d), 10.0 ** -d)
        return f"{_fixed(value, d)} ± {_fixed(shown, d)}"
    d = decimals_above(spread)
    return _fixed(value, d if cap is None else min(d, cap))


# -- recording and formatting the figures ----------------------------------------------------------
@dataclass
class NoiseFloor:
    """Measured spreads by (table, row, column), in the units the tables show, and how they were
    measured (``draws`` K, relative ``scale``)."""

    spreads: dict[Key, float]
    draws: int = 0
    scale: float = DEFAULT_SCALE
    values: dict[Key, float] = field(default_factory=dict)
    robust: dict[Key, float] = field(default_factory=dict)
    _floors: dict[tuple[str, str], float] | None = field(default=None, init=False, repr=False, compare=False)

    def column_floors(self) -> dict[tuple[str, str], float]:
        """The largest finite spread per (table, column)."""
        out: dict[tuple[str, str], float] = {}
        for (table, _, col), s in self.spreads.items():
            if math.isfinite(s):
                out[(table, col)] = max(s, out.get((table, col), 0.0))
        return out

    def spread(self, table: str, row: str, column: str) -> float | None:
        """The entry's spread; for an entry the noise run did not have (another policy or family), its
        column's floor, else that column's floor over the tables of the same kind ("family:…"); else None."""
        s = self.spreads.get((table, row, column))
        if s is not None:
            return s
        if self._floors is None:
            self._floors = self.column_floors()
        floors = self._floors
        if (table, column) in floors:
            return floors[(table, column)]
        kind = table.split(":")[0]
        same = [v for (t, c), v in floors.items() if c == column and t.split(":")[0] == kind]
        return max(same) if same else None

    @classmethod
    def load(cls, path: Path | str) -> "NoiseFloor":
        """A ``noise.csv`` (``write``) back."""
        spreads, values, robust, draws, scale = {}, {}, {}, 0, DEFAULT_SCALE
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            missing = set(NOISE_COLUMNS) - set(reader.fieldnames or ())
            if missing:
                raise ValueError(f"{path}: not a noise file, it lacks the columns {sorted(missing)}")
            for r in reader:
                key = (r["table"], r["row"], r["column"])
                spreads[key], values[key], robust[key] = float(r["spread"]), float(r["value"]), float(r["robust"])
                draws, scale = int(r["K"]), float(r["scale"])
        return cls(spreads, draws, scale, values, robust)


class Figures:
    """Formats the tables' figures and records each: ``fig(table, row, column, value, fmt)`` returns
    the text (rounded to ``floor``'s spread of that entry when a floor is given) and keeps the value
    (``values``, the units shown); ``fig.label(...)`` records a text cell (a policy's name, a rank)."""

    def __init__(self, floor: NoiseFloor | None = None) -> None:
        self.floor = floor
        self.values: dict[Key, float] = {}
        self.formats: dict[Key, str] = {}
        self.labels: dict[Key, str] = {}

    def __call__(self, table: str, row: str, column: str, value: float, fmt: str) -> str:
        return self.group(table, row, [(column, value)], fmt)[0]

    def group(self, table: str, row: str, items: list[tuple[str, float]], fmt: str) -> list[str]:
        """Figures that share a cell ("point [low, high]", "mean ± std"): each recorded under its own
        column, all shown to one precision, that of the largest spread among them."""
        spreads = []
        for column, value in items:
            key = (table, str(row), column)
            self.values[key], self.formats[key] = float(value), fmt
            if self.floor is not None:
                spreads.append(self.floor.spread(*key))
        known = [s for s in spreads if s is not None and not math.isnan(s)]
        spread = max(known) if known else None
        return [format_with_floor(float(v), spread, fmt) for _, v in items]

    def ci(self, table: str, row: str, column: str, t: tuple[float, float, float], fmt: str = ".3f") -> str:
        """"point [low, high]", the three recorded as column, column_ci_low, column_ci_high."""
        p, lo, hi = self.group(table, row, [(column, t[0]), (column + "_ci_low", t[1]), (column + "_ci_high", t[2])], fmt)
        return f"{p} [{lo}, {hi}]"

    def label(self, table: str, row: str, column: str, text: str) -> str:
        self.labels[(table, str(row), column)] = text
        return text


# -- measuring ---------------------------------------------------------------------------------------
DRAW_FILE = "noise_draw.json"  # beside a --noise-draw run's tables: its draw, scale and command


def write_draw(out: Path, draw: int, scale: float, command: str) -> None:
    """Mark ``out`` as perturbed draw ``draw`` (``--noise-draw``; its figures.csv joins a later floor)."""
    import json
    (Path(out) / DRAW_FILE).write_text(json.dumps({"draw": draw, "scale": scale, "command": command}) + "\n")


def load_draws(folders: list[Path], scale: float, command: str) -> list["Figures"]:
    """The figures of earlier ``--noise-draw`` runs (their figures.csv), checked to be distinct draws of
    ``scale`` run with ``command`` except for their --noise-draw and --output (``ValueError`` naming the
    folder otherwise)."""
    import json
    out, seen = [], set()
    strip = re.compile(r"\s--(noise-draw|noise-runs|output)(\s+[^-]\S*)+")
    for folder in map(Path, folders):
        meta_path, fig_path = folder / DRAW_FILE, folder / "figures.csv"
        if not meta_path.is_file() or not fig_path.is_file():
            raise ValueError(f"{folder}: not a --noise-draw run (no {DRAW_FILE} or figures.csv)")
        meta = json.loads(meta_path.read_text())
        if meta["scale"] != scale or meta["draw"] in seen or strip.sub("", meta["command"]) != strip.sub("", command):
            raise ValueError(f"{folder}: draw {meta['draw']} at scale {meta['scale']} of `{meta['command']}` does not "
                             f"join `{command}` at scale {scale} (draws distinct, the same command otherwise)")
        seen.add(meta["draw"])
        fig = Figures()
        with open(fig_path, newline="") as fh:
            for r in csv.DictReader(fh):
                fig.values[(r["table"], r["row"], r["column"])] = float(r["value"])
        out.append(fig)
    return out


def measure(runs: list[Figures], scale: float) -> NoiseFloor:
    """The spread of every figure of ``runs[0]`` (the unperturbed run) over all ``runs`` (it and the
    K perturbed draws): max − min; infinite where the entry is missing or NaN in some runs only."""
    base = runs[0].values
    spreads, robust = {}, {}
    for key, v in base.items():
        vals = np.array([r.values.get(key, np.nan) for r in runs])
        ok = np.isfinite(vals)
        if not ok.any():
            spreads[key] = robust[key] = float("nan")
        elif not ok.all():
            spreads[key] = robust[key] = float("inf")
        else:
            spreads[key] = float(vals.max() - vals.min())
            robust[key] = float(MAD_SCALE * np.median(np.abs(vals - np.median(vals))))
    return NoiseFloor(spreads, len(runs) - 1, scale, dict(base), robust)


def changed_labels(runs: list[Figures]) -> dict[Key, list[str]]:
    """Text cells of ``runs[0]`` that differ in some run: {key: the texts, base first}."""
    out = {}
    for key, text in runs[0].labels.items():
        texts = [r.labels.get(key, "(absent)") for r in runs]
        if len(set(texts)) > 1:
            out[key] = texts
    return out


def write(out: Path, floor: NoiseFloor, base: Figures) -> Path:
    """``noise.csv``: one row per figure (``NOISE_COLUMNS``; value: the unperturbed run's, shown: as
    rounded to its own spread)."""
    path = Path(out) / "noise.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(NOISE_COLUMNS)
        for key, s in floor.spreads.items():
            v = floor.values[key]
            w.writerow([*key, repr(v), format_with_floor(v, s, base.formats.get(key, ".6g")), repr(s),
                        repr(floor.robust[key]), floor.draws, repr(floor.scale)])
    return path


def floor_lines(floor: NoiseFloor) -> list[str]:
    """The per-column floors as printed lines (largest first within each table)."""
    lines = [f"noise floor ({floor.draws} draws, relative scale {floor.scale:g}): largest spread per column"]
    by_table: dict[str, list[tuple[str, float]]] = {}
    for (table, col), s in floor.column_floors().items():
        by_table.setdefault(table, []).append((col, s))
    for table, cols in by_table.items():
        cols.sort(key=lambda cs: -cs[1])
        lines.append(f"  {table}: " + ", ".join(f"{c} {s:.3g}" for c, s in cols))
    unstable = [k for k, s in floor.spreads.items() if math.isinf(s)]
    if unstable:
        lines.append(f"  {len(unstable)} entries NaN or missing in some draws (shown as '–'): "
                     + ", ".join("/".join(k) for k in unstable[:8]) + (" …" if len(unstable) > 8 else ""))
    return lines


def summary(floor: NoiseFloor, runs: list[Figures], command: str, top: int = 20) -> str:
    """``noise.md``: how it was measured, the floor per column, the largest spreads, changed labels."""
    lines = ["# Noise floor of the benchmark tables", "",
             f"Measured by `{command}`: the same episodes rerun {floor.draws} times with every float64 entry of the "
             f"physics state multiplied by (1 + {floor.scale:g}·N(0, 1)) right after each reset (agents/noise.py); "
             "spread = max − min over the unperturbed run and the draws, in the units the tables show; robust = "
             f"{MAD_SCALE} × the median absolute deviation.  A figure rounded to its spread shows its last digit at "
             "the smallest power of ten ≥ the spread; another machine should agree with it to about one unit of "
             "that digit.", "", "## Floor per column", "",
             "| table | column | floor (largest spread) | median spread | entries | with spread > 0 |",
             "|---|---|---|---|---|---|"]
    per: dict[tuple[str, str], list[float]] = {}
    for (table, _, col), s in floor.spreads.items():
        per.setdefault((table, col), []).append(s)
    for (table, col), ss in per.items():
        fin = [s for s in ss if math.isfinite(s)]
        lines.append(f"| {table} | {col} | {max(fin, default=float('nan')):.3g} | "
                     f"{float(np.median(fin)) if fin else float('nan'):.3g} | {len(ss)} | {sum(s > 0 for s in ss)} |")
    lines += ["", f"## The {top} largest spreads relative to their value", "",
              "| table | row | column | value | spread | robust | shown |", "|---|---|---|---|---|---|---|"]
    rel = sorted((k for k, s in floor.spreads.items() if s > 0),
                 key=lambda k: -floor.spreads[k] / max(abs(floor.values[k]), 1e-300))
    for k in rel[:top]:
        fmt = runs[0].formats.get(k, ".6g")
        lines.append(f"| {' | '.join(k)} | {floor.values[k]:.6g} | {floor.spreads[k]:.3g} | {floor.robust[k]:.3g} | "
                     f"{format_with_floor(floor.values[k], floor.spreads[k], fmt)} |")
    changed = changed_labels(runs)
    lines += ["", "## Text cells that change between draws", ""]
    lines += ([f"- {'/'.join(k)}: " + " → ".join(v) for k, v in changed.items()] if changed else ["none"])
    return "\n".join(lines) + "\n"
