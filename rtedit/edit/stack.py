"""The edit stack: records replayed on a decomposition."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rtedit.edit.operations import EditContext, Groups, from_dict


@dataclass(frozen=True)
class EditResult:
    """Sources after the edits and the edited feature matrix.

    Attributes
    ----------
    sources : ndarray of shape (n_frames, k)
        ``u'``.
    extra : ndarray of shape (n_frames, n_dims)
        Feature-space terms from copy-and-add.
    groups : Groups
        The shown components after merges.
    x : ndarray of shape (n_frames, n_dims)
        The edited motion: ``x + P A (u' - u) + extra`` (residual kept), or
        ``E{x} + P A u' + extra`` with ``pure``.
    """

    sources: np.ndarray
    extra: np.ndarray
    groups: Groups
    x: np.ndarray


@dataclass
class EditStack:
    """A list of edit records, replayed in order (undo lives in the editor's session history)."""

    records: list = field(default_factory=list)

    def to_list(self) -> list[dict]:
        return [r.to_dict() for r in self.records]

    @classmethod
    def from_list(cls, items: list[dict]) -> "EditStack":
        return cls([from_dict(d) for d in items])

    def replay(self, model, *, pure: bool = False, load_model=None) -> EditResult:
        """Apply every record, in order, to a fitted :class:`~rtedit.decompose.MotionICA`."""
        u0 = model.sources_
        x0 = model.data_.x
        ctx = EditContext(model.data_.fps, model.mixing_, load_model)
        u, extra, groups = u0, np.zeros_like(x0), Groups.identity(model.n_components_)
        for record in self.records:
            u, extra, groups = record.apply(u, extra, groups, ctx)
        if pure:
            x = model.inverse_transform(u) + extra
        elif not self.records:
            x = x0
        else:
            x = x0 + (u - u0) @ model.mixing_.T + extra
        return EditResult(u, extra, groups, x)
