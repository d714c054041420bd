"""redarm-gym: the redundant boom manipulator of the seed paper among moving obstacles."""

__version__ = "0.1.0"
