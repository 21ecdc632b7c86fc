"""Heartbeats at their period; peers alive -> stale after 3 missed beats -> offline after 3 s; restarts."""
import pytest

from wheelchair_sim.protocol import Receiver, Transmitter
from wheelchair_sim.protocol import messages as m
from wheelchair_sim.protocol.heartbeat import HeartbeatSender, NodeTable, PeerState
from wheelchair_sim.protocol.settings import HeartbeatSettings
from protocol_support import ManualClock


def beats_over(sender, clock, seconds, step=0.01):
    sent = []
    for _ in range(round(seconds / step)):
        beat = sender.due()
        if beat is not None:
            sent.append((round(clock(), 6), beat))
        clock.advance(step)
    return sent


def test_a_node_beats_once_per_period_with_its_uptime():
    clock = ManualClock(50.0)
    sender = HeartbeatSender(m.NodeType.PLANT, clock)
    sender.state = m.NodeState.OPERATIONAL
    sent = beats_over(sender, clock, 1.0)
    assert [t for t, _ in sent] == pytest.approx([50.0 + 0.1 * i for i in range(10)])
    assert [beat.uptime for _, beat in sent] == pytest.approx([0.1 * i for i in range(10)])
    assert all(beat.node_type is m.NodeType.PLANT and beat.state is m.NodeState.OPERATIONAL for _, beat in sent)


def test_a_late_tick_beats_once_and_does_not_burst():
    clock = ManualClock()
    sender = HeartbeatSender(m.NodeType.JOYSTICK, clock, period=0.1)
    assert sender.due() is not None
    clock.advance(1.0)  # the node was paused for ten periods
    assert sender.due() is not None and sender.due() is None


def test_peers_go_alive_stale_offline_by_the_observers_clock():
    clock = ManualClock()
    table = NodeTable(clock, HeartbeatSettings(period=0.1, stale_after_missed=3, offline_after=3.0))
    assert table.state(3) is PeerState.OFFLINE  # never heard
    table.update(3, m.Heartbeat(m.NodeType.PLANT, m.NodeState.OPERATIONAL, m.Health.OK, 1.0))
    assert table.state(3) is PeerState.ALIVE
    clock.advance(0.29)
    assert table.state(3) is PeerState.ALIVE
    clock.advance(0.02)  # three beats missed
    assert table.state(3) is PeerState.STALE
    clock.advance(2.69)
    assert table.state(3) is PeerState.OFFLINE
    table.update(3, m.Heartbeat(m.NodeType.PLANT, m.NodeState.OPERATIONAL, m.Health.OK, 4.0))
    assert table.states() == {3: PeerState.ALIVE}


def test_defaults_are_dronecans():
    table = NodeTable(ManualClock())
    assert table.period == 0.1 and table.stale_after == pytest.approx(0.3) and table.offline_after == 3.0


def test_a_restart_is_noticed_when_uptime_goes_backwards():
    clock = ManualClock()
    table = NodeTable(clock)
    beat = lambda uptime: m.Heartbeat(m.NodeType.NAVIGATION, m.NodeState.OPERATIONAL, m.Health.OK, uptime)
    assert table.update(1, beat(10.0)) is False
    clock.advance(0.1)
    assert table.update(1, beat(10.1)) is False
    clock.advance(0.1)
    assert table.update(1, beat(0.0)) is True
    assert table.peers[1].restarts == 1 and table.restart_events == [(1, pytest.approx(0.2))]


def test_heartbeats_cross_the_link_and_fill_the_table():
    clock = ManualClock()
    receiver = Receiver(clock)
    table = NodeTable(clock)
    nodes = {1: m.NodeType.NAVIGATION, 2: m.NodeType.JOYSTICK, 3: m.NodeType.PLANT, 4: m.NodeType.ESTIMATOR}
    senders = {node: (Transmitter(node), HeartbeatSender(kind, clock)) for node, kind in nodes.items()}
    for _ in range(30):
        for transmitter, heartbeat in senders.values():
            beat = heartbeat.due()
            if beat is not None:
                result = receiver.receive(transmitter.encode(beat))
                assert result.accepted
                table.update(result.node_id, result.message)
        clock.advance(0.01)
    assert table.states() == {node: PeerState.ALIVE for node in nodes}
    assert {node: peer.node_type for node, peer in table.peers.items()} == nodes
    assert all(peer.beats == 3 for peer in table.peers.values())
