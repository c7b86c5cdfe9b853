"""tactile-drake: whole-arm tactile interaction and impedance control of robot arms in Drake."""

__version__ = "0.1.0"
