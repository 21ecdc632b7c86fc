"""The wheelchair CAN protocol: one DBC, MAVLink-style links, integrity and authentication.

- ``dbc``: the message catalogue read from ``configs/wheelchair.dbc`` (identifiers, link fields)
- ``messages``: one typed dataclass per message, SI units
- ``e2e``: CRC-8 SAE J1850 and the rolling counter (AUTOSAR E2E profile 1 style)
- ``secoc``: truncated HMAC-SHA256, freshness values and each link's freshness window, key
  loading (AUTOSAR SecOC style)
- ``codec``: each message's encoder and decoder, generated once from the DBC's signal
  definitions (cantools the reference, checked bit for bit)
- ``frame``: ``Frame``, the light frame record of the in-process bus (``can.Message`` only at
  a real bus and the log writer)
- ``link``: ``Transmitter`` (typed message -> frame) and ``Receiver`` (the one decode path)
- ``link_monitor``: per-link statistics and ok/stale/lost on an injected clock
- ``heartbeat``: HEARTBEAT sending and the node table (alive/stale/offline, restarts)
- ``bus``: bus profiles under ``configs/bus/``, opened through python-can
- ``budget``: frames per second and worst-case bus load of the default message set
- ``settings``: the protocol's settings (``configs/protocol.yaml``: timeouts, heartbeats, the
  counter window, the bad-MAC alarm)
"""
from .link import EncodeError, Reason, Received, Receiver, Rejected, Transmitter
from .link_monitor import LinkMonitor, LinkState, LinkTimeouts
from .settings import ProtocolSettings

__all__ = [
    "EncodeError",
    "LinkMonitor",
    "LinkState",
    "LinkTimeouts",
    "ProtocolSettings",
    "Reason",
    "Received",
    "Receiver",
    "Rejected",
    "Transmitter",
]
