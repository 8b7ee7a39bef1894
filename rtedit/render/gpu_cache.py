"""The renderer's one store of GPU objects: made once per (owner, purpose), released with their owner.

An owner is a layer (its instance buffers, its vertex arrays, its splat
image) or the renderer itself (vertex arrays every layer shares). Objects
stay until their owner is released; nothing is made or released per frame.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable


class GpuCache:
    """GPU objects by owner and purpose.

    The owner object itself is held with its entry, so its ``id`` cannot be
    taken by a new object while the entry lives.
    """

    def __init__(self):
        self._owners: dict[int, tuple[object, dict[str, tuple[Hashable, tuple]]]] = {}

    def get(self, owner, purpose: str, make: Callable[[], tuple], version: Hashable = None) -> tuple:
        """The objects made for ``owner`` and ``purpose``, made by ``make()`` the first time.

        Parameters
        ----------
        owner : object
            A layer, or the renderer for objects every layer shares.
        purpose : str
            What the objects are for (``"skeleton"``, ``"ground"``...).
        make : callable
            Returns a tuple of moderngl objects (``None`` for one not
            needed), all owned by the cache from then on.
        version : hashable, optional
            What the objects were made for (an image size): a different
            value releases them and makes new ones.

        Returns
        -------
        tuple
            What ``make`` returned.
        """
        _, made = self._owners.setdefault(id(owner), (owner, {}))
        entry = made.get(purpose)
        if entry is None or entry[0] != version:
            if entry is not None:
                _release(entry[1])
            entry = made[purpose] = (version, tuple(make()))
        return entry[1]

    def release(self, owner) -> None:
        """Release every object made for ``owner`` (nothing if none was)."""
        _, made = self._owners.pop(id(owner), (None, {}))
        for _, objects in made.values():
            _release(objects)

    def release_all(self) -> None:
        """Release every object of every owner."""
        for owner, _ in list(self._owners.values()):
            self.release(owner)


def _release(objects: tuple) -> None:
    for obj in objects:
        if obj is not None:
            obj.release()
