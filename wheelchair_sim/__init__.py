"""wheelchair_sim: a power-wheelchair simulator that stands in for a real chair on a CAN bus."""

__version__ = "0.1.0"
