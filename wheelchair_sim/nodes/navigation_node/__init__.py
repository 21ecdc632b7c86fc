"""The navigation node (``type: navigation``): Kelouwani 2013's three layers and the chair's
safety, as one node (``docs/navigation_node.md``): ``node`` the step, ``config`` its settings,
``watchdogs`` the failsafe checks, ``perception`` the range sensors and wheel speeds,
``trace`` what it did."""
from .config import BlockedDetection, NavigationConfig
from .node import NavigationNode
from .trace import HumanOnlyChair, Signals, Trace

__all__ = ["BlockedDetection", "HumanOnlyChair", "NavigationConfig", "NavigationNode", "Signals", "Trace"]
