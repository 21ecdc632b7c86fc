"""Bus budget of the default message set: frames per second and worst-case bus load.

A classic frame with an 11-bit identifier and ``n`` data bytes takes at most
``34 + 8n + 13 + floor((34 + 8n - 1) / 4)`` bit times: 34 bits of header that bit stuffing can
touch, the data, 13 bits of CRC delimiter, ACK, end of frame and interframe space, and one
stuff bit per 4 stuffable bits in the worst case (Davis, Burns, Bril, Lukkien 2007,
"Controller Area Network (CAN) schedulability analysis: refuted, revisited and revised").
For 8 bytes that is 135 bits.

Cyclic messages come from their DBC cycle time, one sender each, except HEARTBEAT from every
node; ESTOP is an event and not counted. With a key, every node also sends one SECOC_SYNC per
command link per sync period.

RANGE (the sonar ring, one frame per firing group) counts only when range sensors are fitted
(``range_sensors``: the plant's :class:`~wheelchair_sim.plant.range_sensors.RangeSensorsConfig`;
``wheelchair-sim budget --range-sensors`` takes the default set): ``groups × rate_hz`` frames a
second. The lidar is not on the bus; :func:`lidar_on_can` says what it would take there (three
14-bit ranges a frame, as RANGE carries them), which is why (``docs/range_sensors.md``).

``wheelchair-sim budget`` prints :func:`report` (``--json``: :func:`summary` as one JSON line).
"""
from __future__ import annotations

import dataclasses

from . import dbc
from .messages import Heartbeat, Range

BITRATES = (500_000, 125_000)
DEFAULT_NODES = 4  # navigation controller, joystick driver, plant, estimator
DEFAULT_COMMAND_LINKS = 6  # ESTOP from each of the 4 nodes, WHEEL_CMD, JOYSTICK
LOAD_LIMIT_500K = 0.40


def worst_case_frame_bits(data_bytes: int) -> int:
    """Bit times of a standard-identifier data frame with worst-case stuffing, interframe space included."""
    stuffable = 34 + 8 * data_bytes
    return stuffable + 13 + (stuffable - 1) // 4


@dataclasses.dataclass(frozen=True)
class Line:
    message: str
    period: float  # s
    senders: int
    frames_per_second: float
    bits_per_frame: int

    @property
    def bits_per_second(self) -> float:
        return self.frames_per_second * self.bits_per_frame


def budget(nodes: int = DEFAULT_NODES, authenticated: bool = False, sync_period: float = 1.0,
           command_links: int = DEFAULT_COMMAND_LINKS, catalog: dbc.MessageCatalog | None = None,
           range_sensors=None) -> list[Line]:
    catalog = catalog or dbc.default_catalog()
    lines = []
    for spec in catalog:
        if spec.name == Range.MESSAGE:
            sonar = range_sensors.sonar if range_sensors is not None else None
            if sonar is not None:
                rate = sonar.groups * sonar.rate_hz
                lines.append(Line(spec.name, 1.0 / rate, 1, rate, worst_case_frame_bits(spec.length)))
            continue
        if spec.name == "SECOC_SYNC":
            if authenticated:
                lines.append(Line(spec.name, sync_period, command_links, command_links / sync_period,
                                  worst_case_frame_bits(spec.length)))
            continue
        if spec.cycle_time is None:
            continue
        senders = nodes if spec.name == Heartbeat.MESSAGE else 1
        lines.append(Line(spec.name, spec.cycle_time, senders, senders / spec.cycle_time,
                          worst_case_frame_bits(spec.length)))
    return lines


def lidar_on_can(lidar) -> Line:
    """What a lidar's scans would take as frames of three ranges each (not sent: see above)."""
    frames = -(-lidar.beam_count // Range.SLOTS) * lidar.rate_hz
    return Line("lidar (if on CAN)", 1.0 / frames, 1, frames, worst_case_frame_bits(8))


def load(lines: list[Line], bitrate: int) -> float:
    """Fraction of the bus's bit times taken, worst case."""
    return sum(line.bits_per_second for line in lines) / bitrate


def summary(nodes: int = DEFAULT_NODES, authenticated: bool = False, range_sensors=None) -> dict:
    lines = budget(nodes, authenticated, range_sensors=range_sensors)
    extra = {}
    if range_sensors is not None and range_sensors.lidar is not None:
        lidar = lidar_on_can(range_sensors.lidar)
        extra = {f"load_{rate // 1000}k_with_lidar_on_can": load([*lines, lidar], rate) for rate in BITRATES}
    return {
        "nodes": nodes,
        "authenticated": authenticated,
        "range_sensors": range_sensors is not None,
        "frames_per_second": sum(line.frames_per_second for line in lines),
        "bits_per_second": sum(line.bits_per_second for line in lines),
        **{f"load_{rate // 1000}k": load(lines, rate) for rate in BITRATES},
        **extra,
    }


def report(nodes: int = DEFAULT_NODES, authenticated: bool = False, range_sensors=None) -> str:
    lines = budget(nodes, authenticated, range_sensors=range_sensors)
    rows = [f"{'message':<14}{'period':>9}{'senders':>9}{'frames/s':>10}{'bits/frame':>12}{'bit/s':>10}"]
    for line in lines:
        rows.append(f"{line.message:<14}{line.period * 1000:>7.0f}ms{line.senders:>9}"
                    f"{line.frames_per_second:>10.1f}{line.bits_per_frame:>12}{line.bits_per_second:>10.0f}")
    total = summary(nodes, authenticated, range_sensors)
    rows.append(f"{'total':<14}{'':>9}{'':>9}{total['frames_per_second']:>10.1f}{'':>12}"
                f"{total['bits_per_second']:>10.0f}")
    for rate in BITRATES:
        rows.append(f"worst-case bus load at {rate // 1000} kbit/s: {100 * total[f'load_{rate // 1000}k']:.1f} %")
    if range_sensors is not None and range_sensors.lidar is not None:
        lidar = lidar_on_can(range_sensors.lidar)
        rows.append(f"the lidar on CAN would add {lidar.frames_per_second:.0f} frames/s: "
                    + ", ".join(f"{100 * total[f'load_{rate // 1000}k_with_lidar_on_can']:.1f} % at "
                                f"{rate // 1000} kbit/s" for rate in BITRATES)
                    + " (it has its own link)")
    return "\n".join(rows)
