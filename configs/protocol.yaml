# Link-layer settings of the wheelchair bus (wheelchair_sim.protocol.settings.ProtocolSettings).
# Times are seconds on each node's own clock, so they hold in sped-up lockstep runs.

# Largest accepted step of the 4-bit counter: up to max_counter_jump - 1 frames may go missing
# in a row and still be counted exactly; a bigger jump is rejected as stale and the link
# resynchronises (authenticated links wait for SECOC_SYNC).
max_counter_jump: 3

# A cyclic link is stale after this many of its DBC periods without a good frame, lost after
# lost_after seconds. Event messages (ESTOP) use lost_after for both.
stale_after_periods: 3
lost_after: 1.0

# Per message overrides, e.g. a tighter joystick watchdog:
links:
  JOYSTICK: {stale_after: 0.05, lost_after: 0.5}
  WHEEL_CMD: {stale_after: 0.05, lost_after: 0.5}

# Seconds between SECOC_SYNC frames of each authenticated command link (only with a key).
sync_period: 1.0

# Frame timestamps are on the receiver's clock (true in lockstep runs), so latency is measured.
latency_from_timestamps: false

heartbeat:
  # period: 0.1          # default: the DBC cycle time of HEARTBEAT
  stale_after_missed: 3  # as DroneCAN
  offline_after: 3.0
