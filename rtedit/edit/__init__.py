"""Edits as data: operation records, the edit stack, style transfer, post-processing (numeric core)."""

from rtedit.edit.operations import (
           CopyAdd,
           Edit,
           EditError,
           Merge,
           Replace,
           Scale,
           Translate,
           window,
)
from rtedit.edit.stack import EditResult, EditStack

__all__ = ["Edit", "EditError", "Scale", "Translate", "Replace", "Merge", "CopyAdd", "window",
           "EditStack", "EditResult"]
