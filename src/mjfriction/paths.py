"""Where the package finds its models and scenarios (source checkout or installed wheel)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["models_dir", "scenarios_dir", "model_xml"]

_PKG = Path(__file__).resolve().parent


def _data(name: str) -> Path:
    checkout = _PKG.parent.parent / name  # src/mjfriction -> repository root
    if checkout.is_dir():
        return checkout
    return _PKG / "_data" / name


def models_dir() -> Path:
    """Folder holding one sub-folder per model."""
    return _data("models")


def scenarios_dir() -> Path:
    """Folder holding the shipped scenario files."""
    return _data("scenarios")


def model_xml(name: str) -> Path:
    """Path of the MJCF of model ``name`` (``models/<name>/<name>.xml``)."""
    return models_dir() / name / f"{name}.xml"
