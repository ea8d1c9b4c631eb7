"""feelgrasp: grasp analysis and planning for multi-fingered hands."""

from ._native import __version__, quality, quality_many

__all__ = ["__version__", "quality", "quality_many"]
