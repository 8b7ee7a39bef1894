"""Colours the panels share, so that one thing looks the same everywhere."""

SELECTED = (1.0, 0.78, 0.25, 1.0)   # the selected component: grid cell, Weights row, its curve
SELECTED_ABGR = 0xFF40C8FF          # the same colour packed for ImGui draw lists
TEXT_ABGR = 0xFFE6E4E1
ERROR = (1.0, 0.45, 0.4, 1.0)
WARNING = (1.0, 0.8, 0.3, 1.0)
