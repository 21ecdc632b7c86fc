"""The DBC is the one definition of the bus: every message, layout, unit, range and rate."""
import dataclasses
import enum
import typing

import cantools
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.protocol import dbc
from wheelchair_sim.resources import config_path

DESIGN_MESSAGES = {"ESTOP", "WHEEL_CMD", "JOYSTICK", "WHEEL_ODOM", "IMU", "POSE", "POSE_HEADING", "STATUS",
                   "HEARTBEAT"}
COMMANDS = {"ESTOP", "WHEEL_CMD", "JOYSTICK"}
CATALOG = dbc.default_catalog()


def test_every_message_of_the_design_is_a_classic_8_byte_frame():
    database = cantools.database.load_file(str(config_path("wheelchair.dbc")))
    names = {message.name for message in database.messages}
    assert DESIGN_MESSAGES <= names
    for message in database.messages:
        assert message.length == 8 and not message.is_fd and not message.is_extended_frame, message.name
        assert sum(signal.length for signal in message.signals) <= 64


def test_identifiers_are_function_code_plus_node_id_in_design_priority_order():
    order = ["ESTOP", "WHEEL_CMD", "JOYSTICK", "WHEEL_ODOM", "IMU", "POSE", "POSE_HEADING", "STATUS", "HEARTBEAT"]
    ids = [CATALOG.by_name[name].dbc.frame_id for name in order]
    assert ids == sorted(ids)
    assert all(frame_id % 0x80 == 0 for frame_id in ids)
    assert dbc.frame_id(CATALOG.by_name["HEARTBEAT"].function_code, 5) == 0x705  # as CANopen 0x700 + id
    assert dbc.split_frame_id(0x181) == (3, 1)


def test_every_signal_states_its_range_and_physical_signals_their_unit():
    for spec in CATALOG:
        for signal in spec.dbc.signals:
            assert signal.minimum is not None and signal.maximum is not None, (spec.name, signal.name)
            assert signal.minimum <= signal.maximum
            physical = not signal.choices and signal.name not in dbc.LINK_FIELDS + ("buttons", "freshness_high", "r_a", "confidence")
            if physical:
                assert signal.unit, f"{spec.name}.{signal.name} has no unit"


def test_cycle_times_are_dbc_attributes_matching_the_design():
    periods = {spec.name: spec.cycle_time for spec in CATALOG}
    assert periods["WHEEL_CMD"] == periods["JOYSTICK"] == periods["WHEEL_ODOM"] == periods["IMU"] == 0.010
    assert periods["POSE"] == periods["POSE_HEADING"] == 0.020
    assert periods["STATUS"] == periods["HEARTBEAT"] == 0.100
    assert periods["ESTOP"] is None  # an event
    assert CATALOG.by_name["ESTOP"].dbc.dbc.attributes["GenMsgSendType"].value == 1  # "Event"


def test_resolution_suits_the_physics():
    def signal(message, name):
        return CATALOG.by_name[message].dbc.get_signal_by_name(name)

    assert signal("WHEEL_CMD", "left").scale == 0.001  # rad/s
    assert signal("WHEEL_CMD", "left").maximum >= 1.67 / 0.17  # top speed on a 0.17 m wheel
    assert signal("POSE", "x").scale == 0.001 and signal("POSE", "x").maximum >= 8000  # 1 mm over 8 km
    assert signal("POSE_HEADING", "theta").scale == 0.0001
    assert signal("POSE_HEADING", "theta").maximum >= 3.14159265  # heading in (-pi, pi]
    assert signal("JOYSTICK", "forward").minimum == -1000 and signal("JOYSTICK", "forward").maximum == 1000


def test_every_payload_frame_has_counter_and_crc_and_every_command_frame_a_mac():
    for spec in CATALOG:
        if spec.name == "SECOC_SYNC":
            assert spec.crc is None and spec.counter is None and spec.mac is not None
            continue
        assert spec.crc == dbc.BitField(0, 8) and spec.counter == dbc.BitField(8, 4), spec.name
        assert (spec.mac is not None) == (spec.name in COMMANDS), spec.name
    assert {name: CATALOG.by_name[name].mac.length for name in COMMANDS} == {"ESTOP": 32, "JOYSTICK": 24,
                                                                              "WHEEL_CMD": 20}


def test_typed_messages_have_exactly_the_dbc_payload_signals():
    for spec in CATALOG:
        payload = {signal.name for signal in spec.dbc.signals if signal.name not in dbc.LINK_FIELDS}
        assert {field.name for field in dataclasses.fields(spec.cls)} == payload, spec.name


def test_enumerations_mirror_the_dbc_value_tables():
    # From the DBC as cantools alone reads it: every value table, whatever the catalogue found.
    database = cantools.database.load_file(str(config_path("wheelchair.dbc")))
    tables = {(message.name, signal.name): {int(value): str(label) for value, label in signal.choices.items()}
              for message in database.messages for signal in message.signals if signal.choices}
    assert {"ESTOP", "WHEEL_CMD", "STATUS", "HEARTBEAT", "SECOC_SYNC"} <= {message for message, _ in tables}
    for (message, name), table in tables.items():
        spec = CATALOG.by_name[message]
        enum_type = typing.get_type_hints(spec.cls)[name]
        assert issubclass(enum_type, enum.IntEnum), f"{message}.{name} has a value table but is {enum_type}"
        assert table == {member.value: member.name for member in enum_type}, (message, name)
        assert dict(spec.enums).get(name) is enum_type, f"{message}.{name}: the catalogue missed its enum"
        assert next(check.choices for check in spec.checks if check.name == name) == set(table), (message, name)
    # and no enum field without a table
    enum_fields = {(spec.name, name) for spec in CATALOG for name, hint in typing.get_type_hints(spec.cls).items()
                   if isinstance(hint, type) and issubclass(hint, enum.IntEnum)}
    assert enum_fields == set(tables)


def test_data_ids_are_distinct():
    data_ids = [spec.e2e_data_id for spec in CATALOG]
    assert len(set(data_ids)) == len(data_ids) and 0 not in data_ids


def test_a_broken_dbc_is_refused_with_the_file_and_reason(tmp_path):
    text = config_path("wheelchair.dbc").read_text()
    broken = tmp_path / "broken.dbc"
    broken.write_text(text.replace("BO_ 384 JOYSTICK: 8 JOYSTICK", "BO_ 385 JOYSTICK: 8 JOYSTICK")
                      .replace("BA_ \"GenMsgCycleTime\" BO_ 384", "BA_ \"GenMsgCycleTime\" BO_ 385")
                      .replace("BA_ \"E2EDataID\" BO_ 384", "BA_ \"E2EDataID\" BO_ 385")
                      .replace("CM_ BO_ 384", "CM_ BO_ 385").replace("CM_ SG_ 384", "CM_ SG_ 385"))
    with pytest.raises(ConfigError, match=r"broken\.dbc: JOYSTICK: must be defined at node id 0"):
        dbc.load(broken)
    with pytest.raises(ConfigError, match="file not found"):
        dbc.load(tmp_path / "missing.dbc")
    renamed = tmp_path / "renamed.dbc"
    renamed.write_text(text.replace("SG_ forward :", "SG_ fwd :"))
    with pytest.raises(ConfigError, match=r"renamed\.dbc: JOYSTICK: signals .* but Joystick has"):
        dbc.load(renamed)


def test_the_shipped_dbc_decodes_with_cantools_alone_using_the_function_code_mask():
    database = cantools.database.load_file(str(config_path("wheelchair.dbc")), frame_id_mask=dbc.FUNCTION_MASK)
    assert database.get_message_by_frame_id(0x105).name == "WHEEL_CMD"
    assert database.get_message_by_frame_id(0x704).name == "HEARTBEAT"
