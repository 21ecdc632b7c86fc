"""Node types by name, as a scenario file names them (like python-can's interface names).

Each entry is a :class:`~wheelchair_sim.nodes.base.Node` subclass with a ``Config`` model of
its own parameters; :func:`build` validates a scenario's parameters against it.
"""
from __future__ import annotations

from typing import Any

from .. import config
from .base import Node, RunContext
from .estimator_node import EstimatorNode
from .joystick_node import ScriptedJoystick
from .manual_drive import ManualDrive
from .navigation_node import NavigationNode
from .plant_node import PlantNode

NODE_TYPES: dict[str, type[Node]] = {
    "plant": PlantNode,
    "scripted_joystick": ScriptedJoystick,
    "manual_drive": ManualDrive,
    "estimator": EstimatorNode,
    "navigation": NavigationNode,
}


def node_class(type_name: str) -> type[Node]:
    try:
        return NODE_TYPES[type_name]
    except KeyError:
        raise config.ConfigError(
            f"unknown node type {type_name!r}; known: {', '.join(sorted(NODE_TYPES))}") from None


def validate_params(type_name: str, params: dict[str, Any], source: str):
    """The node type's ``Config`` built from ``params``; errors name ``source``."""
    return config.validate(node_class(type_name).Config, params, source)


def build(type_name: str, name: str, node_id: int, context: RunContext,
          params: dict[str, Any] | None = None, source: str = "<scenario>") -> Node:
    """A node of type ``type_name`` named ``name``."""
    cls = node_class(type_name)
    return cls(name, node_id, context, validate_params(type_name, params or {}, source))
