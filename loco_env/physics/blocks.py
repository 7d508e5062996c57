"""Flat layouts declared once: an ordered table of named blocks from which slot constants and sizes
are derived at import (physics/layout.py, the kernel's scratch, the drives, sensors, reward, info)."""
from __future__ import annotations


class Blocks:
    """An ordered table of named blocks ``(name, width, unit[, kind])`` laid end to end in a flat
    array: the one place a flat layout is written down.  ``offsets()`` gives each block's first
    slot in table order (unpack it into the slot constants: a block added to the table and not to
    the unpacking fails at import), ``size`` the array length, ``kind`` groups blocks for their
    users (the info keys)."""

    def __init__(self, *blocks: tuple) -> None:
        self.blocks = tuple((b[0], int(b[1]), b[2], b[3] if len(b) > 3 else "") for b in blocks)
        names = [b[0] for b in self.blocks]
        if len(set(names)) != len(names) or any(b[1] < 1 for b in self.blocks):
            raise ValueError(f"blocks need distinct names and widths >= 1: {self.blocks}")
        starts, at = [], 0
        for b in self.blocks:
            starts.append(at)
            at += b[1]
        self._offsets, self.size = tuple(starts), at

    def offsets(self) -> tuple[int, ...]:
        return self._offsets

    def named(self, kind: str) -> tuple[tuple[str, int], ...]:
        """(name, offset) of the blocks of one kind, in table order."""
        return tuple((b[0], o) for b, o in zip(self.blocks, self._offsets) if b[3] == kind)


def union_size(*families: Blocks) -> int:
    """Size of a slot vector that several families read with their own meanings (the drives' motor
    state and parameters): the largest family's."""
    return max(f.size for f in families)
