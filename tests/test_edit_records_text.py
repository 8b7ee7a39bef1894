"""Edit records as the Edits panel shows them: numbers formatted for people."""

from __future__ import annotations

import pytest

from rtedit.app.panels.edits import record_text
from rtedit.edit import CopyAdd, Merge, Replace, Scale, Translate


@pytest.mark.parametrize("record,text", [
    (Scale(1, 1.9170000553131104), "scale component 2: x1.92"),
    (Scale(0, 0.0, (10, 80), 0.2), "scale component 1: x0, frames 10:80, fade 0.2 s"),
    (Translate(2, -0.5), "translate component 3: -0.5 sd"),
    (Replace(0, (20, 30), 200, 0.0), "replace component 1: frames 20:30 to frame 200"),
    (Merge((0, 3), (2.0, 0.5)), "merge components 1+4: weights 2, 0.5"),
    (CopyAdd("/data/models/run.npz", 1, 0.75), "copy add component 2: from run.npz, gain 0.75"),
])
def test_records_read_as_sentences(record, text):
    assert record_text(record.to_dict()) == text
