"""Declared vector layouts: each block names the slots of its vectors, with units.

A block (the sensors, the range keeper, the target, the metrics, the air, the loop itself)
declares its parameter and state vectors as a :class:`Layout` of :class:`Slot` s; the engine's
vectors are assembled from the blocks' layouts (a slot may hold a whole sub-block), and the
history's channels are named by the slots that record them. No index is kept by hand: a slot's
index follows from the declaration's order.

``layout.index`` is an :class:`enum.IntEnum` of every slot's first element, which compiled code
reads as a constant (``P[PAR.dt_s]``), as laws read ``obs[OBS.alpha_rad]``; ``layout.end`` one of
every slot's end, for views (``W[SCR.air : SCR_END.air]``). A sub-block's slots
appear flattened under the sub-block's name (``PAR.sensors_seed`` is ``PAR.sensors`` +
``SENSOR.seed``), so the compiled code and the packing name the same element alike.
(The design's architecture.md, "As the house grows: blocks, not slots"; docs/architecture.md
says how to add a block.)
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np


class SlotIndex(enum.IntEnum):
    """The base of every layout's index enums: a member pickles as its plain index (the enums are
    made at import, under no importable name)."""

    def __reduce_ex__(self, protocol):
        return int, (int(self),)


@dataclass(frozen=True)
class Slot:
    """One named part of a vector.

    ``name`` an identifier whose suffix names the unit where a bare number could be misread
    (``speed_fps``, ``alpha_rad``); ``unit`` the unit ("-" for a pure number, code or flag);
    ``size`` the elements it holds (a sub-block's size when ``block`` is given); ``doc`` what it
    is. A history slot names its public channel: ``channel`` (SI or degrees), ``channel_unit``
    and ``scale``, the factor from the slot's unit to the channel's.
    """

    name: str
    unit: str = "-"
    doc: str = ""
    size: int = 1
    block: Layout | None = None
    channel: str = ""
    channel_unit: str = ""
    scale: float = 1.0

    @staticmethod
    def of(name: str, block: Layout, doc: str = "") -> Slot:
        """A slot that holds the whole of another block's vector."""
        return Slot(name, "-", doc or block.doc, block.size, block)

    @staticmethod
    def recorded(name: str, unit: str, doc: str, channel: str, channel_unit: str, scale: float) -> Slot:
        """A one-element slot the history records as the public ``channel`` (in ``channel_unit``,
        ``scale`` times the slot's value)."""
        return Slot(name, unit, doc, channel=channel, channel_unit=channel_unit, scale=scale)


@dataclass(frozen=True)
class Layout:
    """The named slots of one vector, in order (see the module docstring)."""

    name: str
    slots: tuple[Slot, ...]
    doc: str = ""
    index: type[SlotIndex] = field(init=False, repr=False, compare=False)
    end: type[SlotIndex] = field(init=False, repr=False, compare=False)
    size: int = field(init=False)

    def __post_init__(self) -> None:
        members: list[tuple[str, int]] = []
        ends: list[tuple[str, int]] = []
        seen: set[str] = set()
        offset = 0
        for slot in self.slots:
            if slot.size < 0 or (slot.block is not None and slot.size != slot.block.size):
                raise ValueError(f"{self.name}: slot {slot.name!r} has a wrong size {slot.size}")
            names = [(slot.name, 0, slot.size)]
            if slot.block is not None:
                names += [(f"{slot.name}_{sub}", at, n) for sub, (at, n) in slot.block.extents().items()]
            for name, at, n in names:
                if name in seen:
                    raise ValueError(f"{self.name}: slot {name!r} is declared twice")
                seen.add(name)
                members.append((name, offset + at))
                ends.append((name, offset + at + n))
            offset += slot.size
        object.__setattr__(self, "size", offset)
        object.__setattr__(self, "index", SlotIndex(self.name, members, module=__name__))
        object.__setattr__(self, "end", SlotIndex(self.name + "End", ends, module=__name__))

    def offsets(self) -> dict[str, int]:
        """Every slot's (and every sub-block slot's, flattened) first index, by name."""
        return {name: int(member) for name, member in self.index.__members__.items()}

    def extents(self) -> dict[str, tuple[int, int]]:
        """(first index, size) of every slot, flattened as :meth:`offsets`."""
        return {
            name: (int(member), int(self.end[name]) - int(member)) for name, member in self.index.__members__.items()
        }

    def leaves(self) -> list[tuple[str, int, Slot]]:
        """(flattened name, first index, slot) of every slot that holds no sub-block, in order."""
        out = []
        for slot in self.slots:
            start = int(self.index[slot.name])
            if slot.block is None:
                out.append((slot.name, start, slot))
            else:
                out += [(f"{slot.name}_{name}", start + at, s) for name, at, s in slot.block.leaves()]
        return out

    def span(self, name: str) -> slice:
        """The elements of the slot ``name`` (a sub-block's slots by their flattened names too)."""
        return slice(int(self.index[name]), int(self.end[name]))

    def pack(self, values: Mapping[str, float | Sequence[float] | np.ndarray]) -> np.ndarray:
        """The vector holding ``values`` (one per top-level slot, all of them; a sub-block or a
        multi-element slot takes a sequence of its size)."""
        unknown = set(values) - {s.name for s in self.slots}
        if unknown:
            raise KeyError(f"{self.name}: no slot {sorted(unknown)[0]!r}")
        out = np.zeros(self.size)
        for s in self.slots:
            if s.name not in values:
                if s.size == 0:
                    continue
                raise KeyError(f"{self.name}: slot {s.name!r} has no value")
            value = np.asarray(values[s.name], dtype=float)
            if value.size != s.size:
                raise ValueError(f"{self.name}: slot {s.name!r} takes {s.size} values, got {value.size}")
            out[self.span(s.name)] = value.reshape(-1)
        return out
