"""The design vector and the mass breakdown (docs/model.md §2, §3), built from the extension's
design table: a variable added to the table in Rust appears here with no edit (its field as an
attribute, its short name as an attribute and a key, its part of the masses)."""

from __future__ import annotations

from typing import Any, Dict, Iterable, Iterator, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _octcd
from .errors import InputError


class Var(NamedTuple):
    """One row of the design table."""

    name: str
    field: str
    unit: str
    symbol: str
    label: str
    part: str
    base: float
    #: Whether a design may leave it out (the variables after the paper's).
    optional: bool


#: The design variables, in the order of every design vector.
TABLE: Tuple[Var, ...] = tuple(Var(*v) for v in _octcd.design_vars())
NAMES: Tuple[str, ...] = tuple(v.name for v in TABLE)
FIELDS: Tuple[str, ...] = tuple(v.field for v in TABLE)
#: The paper's free variables, those a design may not leave out (the default of every ``vars``).
PAPER_VARS: Tuple[str, ...] = tuple(v.name for v in TABLE if not v.optional)


def var_names(vars: Optional[Iterable[str]]) -> Tuple[str, ...]:
    """The variables ``vars`` (names, or one text ``"d,pg"``; default the paper's three),
    each checked against the table."""
    if vars is None:
        return PAPER_VARS
    names = tuple(v.strip() for v in vars.split(",")) if isinstance(vars, str) else tuple(vars)
    for name in names:
        if name not in NAMES:
            e = InputError(f"vars: `{name}` is not a design variable; they are {', '.join(NAMES)}")
            e.param = "vars"
            raise e
    return names


def _index(key: str) -> int:
    for i, v in enumerate(TABLE):
        if key == v.name or key == v.field:
            return i
    raise KeyError(key)


class _Values:
    """An immutable tuple of named numbers, equal and hashed by value and type, each number an
    attribute made from the design table (:func:`_attribute`)."""

    __slots__ = ("_values",)
    _values: Tuple[float, ...]

    def __init__(self, values: Iterable[float]):
        object.__setattr__(self, "_values", tuple(float(v) for v in values))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"a {type(self).__name__} is immutable")

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._values == self._values

    def __hash__(self) -> int:
        return hash(self._values)

    def __reduce__(self) -> Tuple[Any, ...]:
        return (type(self), self._values)


def _attribute(i: int, doc: str) -> property:
    return property(lambda self: self._values[i], doc=doc)


class Design(_Values):
    """A turbine design (docs/model.md §2): one value per variable of the design table, each
    defaulting to the paper's baseline.

    ``Design(20.0, 700.0, 31.215)`` takes the values in the table's order
    (:attr:`Design.vars`); keywords name them by field (``cable_length_m=700``) or by short
    name (``cable=700``). Each variable is an attribute under both names
    (``design.rotor_diameter_m``, ``design.d``), and a key under its short name
    (``design["d"]``): a design is a read-only mapping of the variables' values in their units.
    """

    __slots__ = ()

    #: The variables' short names, in order.
    vars: Tuple[str, ...] = NAMES
    #: Each variable's unit, by short name.
    units: Dict[str, str] = {v.name: v.unit for v in TABLE}

    def __init__(self, *values: float, **named: float):
        if len(values) > len(TABLE):
            raise TypeError(f"Design takes at most {len(TABLE)} values ({', '.join(NAMES)}), not {len(values)}")
        out = [v.base for v in TABLE]
        given = set()
        for i, value in enumerate(values):
            out[i] = float(value)
            given.add(i)
        for key, value in named.items():
            try:
                i = _index(key)
            except KeyError:
                raise TypeError(f"Design has no variable `{key}`; they are {', '.join(FIELDS)}") from None
            if i in given:
                raise TypeError(f"Design got {TABLE[i].field} twice")
            out[i] = float(value)
            given.add(i)
        super().__init__(out)

    @classmethod
    def base(cls) -> "Design":
        """The paper's baseline design (700 kW, 20 m rotor)."""
        return cls()

    @classmethod
    def from_array(cls, x: Sequence[float], vars: Optional[Iterable[str]] = None,
                   base: Optional["Design"] = None) -> "Design":
        """The design whose variables ``vars`` (default the paper's three) are ``x``, in their
        units, the others those of ``base`` (default the baseline)."""
        names = var_names(vars)
        values = np.asarray(x, dtype=float).reshape(-1)
        if values.shape[0] != len(names):
            e = InputError(f"design: {values.shape[0]} values for the {len(names)} variables {','.join(names)}")
            e.param = "design"
            raise e
        out = list((base or cls()).to_array())
        for name, value in zip(names, values):
            out[NAMES.index(name)] = float(value)
        return cls(*out)

    @classmethod
    def from_dict(cls, values: Dict[str, float]) -> "Design":
        """The design of a report's ``{field: value}`` (``rotor_diameter_m``, ...)."""
        return cls(*(values[f] for f in FIELDS))

    def to_array(self, vars: Optional[Iterable[str]] = None) -> np.ndarray:
        """The values of ``vars`` (default every variable, in order), in their units."""
        if vars is None:
            return np.array(self._values, dtype=float)
        return np.array([self._values[NAMES.index(n)] for n in var_names(vars)], dtype=float)

    def to_dict(self) -> Dict[str, float]:
        """``{field: value}``, as reports give a design."""
        return dict(zip(FIELDS, self._values))

    def replace(self, **named: float) -> "Design":
        """This design with the variables ``named`` (by field or short name) changed."""
        out = list(self._values)
        for key, value in named.items():
            try:
                out[_index(key)] = float(value)
            except KeyError:
                raise TypeError(f"Design has no variable `{key}`") from None
        return type(self)(*out)

    def __getitem__(self, name: str) -> float:
        if name not in NAMES:
            raise KeyError(name)
        return self._values[NAMES.index(name)]

    def __iter__(self) -> Iterator[str]:
        return iter(NAMES)

    def __len__(self) -> int:
        return len(NAMES)

    def __contains__(self, name: object) -> bool:
        return name in NAMES

    def keys(self) -> Tuple[str, ...]:
        """The variables' short names."""
        return NAMES

    def values(self) -> Tuple[float, ...]:
        """The values, in order."""
        return self._values

    def items(self) -> List[Tuple[str, float]]:
        """(short name, value) pairs, in order."""
        return list(zip(NAMES, self._values))

    def __repr__(self) -> str:
        parts = ", ".join(f"{v.name}={value:g} {v.unit}" for v, value in zip(TABLE, self._values))
        return f"Design({parts})"


for _i, _v in enumerate(TABLE):
    for _name in (_v.field, _v.name):
        setattr(Design, _name, _attribute(_i, f"{_v.label[0].upper()}{_v.label[1:]}, {_v.unit}."))


#: The attributes of a mass breakdown, one per variable's part (``rotor_kg``, ...) and the total.
MASS_FIELDS: Tuple[str, ...] = tuple(f"{v.part}_kg" for v in TABLE) + ("total_kg",)


class MassBreakdown(_Values):
    """A design's masses, kg (docs/model.md §3): one part per design variable
    (``rotor_kg``, ...: :data:`MASS_FIELDS`) and ``total_kg``, which also holds the rest of the
    structure."""

    __slots__ = ()

    def __init__(self, *values: float):
        if len(values) != len(MASS_FIELDS):
            raise TypeError(f"MassBreakdown takes {len(MASS_FIELDS)} values ({', '.join(MASS_FIELDS)})")
        super().__init__(values)

    @classmethod
    def from_dict(cls, masses: Dict[str, float]) -> "MassBreakdown":
        """The breakdown of a report's ``{part: kg, "total": kg}``."""
        return cls(*(masses[v.part] for v in TABLE), masses["total"])

    def to_dict(self) -> Dict[str, float]:
        """``{attribute: kg}``."""
        return dict(zip(MASS_FIELDS, self._values))

    @property
    def rest_kg(self) -> float:
        """The rest of the structure: the total less the parts, kg."""
        return self._values[-1] - sum(self._values[:-1])

    def __repr__(self) -> str:
        parts = ", ".join(f"{f}={value:.0f}" for f, value in zip(MASS_FIELDS, self._values))
        return f"MassBreakdown({parts})"


for _i, _f in enumerate(MASS_FIELDS):
    setattr(MassBreakdown, _f, _attribute(_i, f"{_f}, kg."))


def design_values(design: Any, vars: Optional[Iterable[str]] = None,
                  base: Optional[Design] = None) -> Optional[List[float]]:
    """Every variable of ``design``: a :class:`Design`, or the values of ``vars`` (default the
    paper's three), the others ``base``'s (default the baseline); ``None`` stays ``None``."""
    if design is None:
        return None
    if isinstance(design, Design):
        return list(design.values())
    return list(Design.from_array(design, vars, base).values())
