"""The report's page templates (package data beside this module)."""
import os


def template(name: str) -> str:
    """The text of template `name` (report.html, animation.html)."""
    with open(os.path.join(os.path.dirname(__file__), name)) as handle:
        return handle.read()
