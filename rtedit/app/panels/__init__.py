"""The editor's panels, one module each; every panel is ``draw(session, ui)``."""
