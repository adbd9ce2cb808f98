"""Objects that hold a Rust game or search refuse to be copied or pickled, with a clear error,
rather than share their state silently (``copy.copy`` of a plain Python object would)."""

from __future__ import annotations


class NoCopy:
    """Refuses ``copy.copy``, ``copy.deepcopy`` and ``pickle`` with a ``TypeError`` that says
    how to make another one (``_remake``)."""

    _remake = "construct a new one with the same arguments"

    def _refuse(self, what: str):
        raise TypeError(
            f"a {type(self).__name__} cannot be {what}: it holds a game or a search in Rust; "
            f"{self._remake}"
        )

    def __copy__(self):
        self._refuse("copied")

    def __deepcopy__(self, memo):
        self._refuse("deep-copied")

    def __reduce_ex__(self, protocol):
        self._refuse("pickled")
