"""Dict-style read access, deprecated, for the result dataclasses that replaced plain dicts."""

from __future__ import annotations

import dataclasses
import warnings


class DictAccess:
    """Mixin for a dataclass that used to be a dict: ``r["key"]`` still reads ``r.key``.

    The dict forms (``r["key"]``, ``"key" in r``, ``r.get("key")``) warn with a
    :class:`DeprecationWarning` and go in the next release (docs/design.md,
    Conventions); :meth:`to_dict` is the supported way to get a dict.
    """

    def to_dict(self) -> dict:
        """All fields as a plain dict (JSON-ready: numbers, strings, booleans and None)."""
        return dataclasses.asdict(self)

    def _field(self, key: str):
        if not isinstance(key, str) or key not in {f.name for f in dataclasses.fields(self)}:
            raise KeyError(key)
        return getattr(self, key)

    def _warn(self, form: str) -> None:
        name = type(self).__name__
        warnings.warn(
            f"{form.format(name)} is deprecated: use the attribute (or {name}.to_dict())",
            DeprecationWarning,
            stacklevel=3,
        )

    def __getitem__(self, key: str):
        self._warn("{}[key]")
        return self._field(key)

    def __contains__(self, key) -> bool:
        # A field that does not apply to the run is None: the old dict had no such key.
        self._warn("'key' in {}")
        try:
            return self._field(key) is not None
        except KeyError:
            return False

    def get(self, key: str, default=None):
        """The field ``key`` (None counts as missing), else ``default``; deprecated."""
        self._warn("{}.get(key)")
        try:
            value = self._field(key)
        except KeyError:
            return default
        return default if value is None else value
