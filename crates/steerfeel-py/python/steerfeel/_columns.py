"""``Columns``: the dict of NumPy columns that ``steerfeel.simulate`` returns, with the unit of
every column in its ``units`` attribute (a plain dict of arrays otherwise, so
``pandas.DataFrame(columns)`` and ``dict(columns)`` work as before)."""

from typing import Any, Mapping


class Columns(dict):
    """A dict ``{column: 1-D float64 array}`` with ``units``: ``{column: SI unit}`` (``"s"``,
    ``"rad"``, ``"rad/s"``, ``"m"``, ``"m/s"``, ``"N m"``, ``"N"``). Pickles and copies with its
    units."""

    def __init__(self, columns: Mapping[str, Any] = (), units: Mapping[str, str] = ()) -> None:
        super().__init__(columns)
        #: The SI unit of every column, by name.
        self.units: dict[str, str] = dict(units)

    def __reduce__(self):
        return (Columns, (dict(self), self.units))

    def copy(self) -> "Columns":
        return Columns(self, self.units)
