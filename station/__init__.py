"""Shape-Haptics Station: measure, characterize and report on Shape-Haptics mechanisms."""

__version__ = "0.1.0"
