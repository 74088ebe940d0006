# Example CAN settings: the `can:` and `protocol:` sections the daemon's
# configuration embeds (hal::parseCanConfig, daemon::can::parseProtocolConfig).
# See docs/can-protocol.md. Checked by the test CanExampleConfig.

can:
  # socketcan: a CAN_RAW socket on `interface`; candump: write what would be
  # sent to a candump log (and read commands from another); memory: tests.
  # With socketcan or memory, `log: {output: FILE}` keeps a candump copy of
  # what was sent beside the bus (no input). Lines are written whole; a full
  # disk is retried once a second (docs/can-protocol.md).
  transport: candump
  interface: can0
  fd: false
  log:
    output: camploc-can.log    # relative to this file's folder
    input: commands.log        # `camploc can send ... --log commands.log` appends here

protocol:
  source_address: 128          # camploc (0x80); the ids in config/camploc.dbc assume it
  controller_address: 39       # the vehicle controller (0x27); 255 accepts any
  priority_pose: 2             # NMEA 2000 129025 / 127250
  priority_safety: 3           # SitePosition, SiteHeading, LocalizationStatus, CommandAck
  priority_health: 6           # Heartbeat, CanDiagnostics, J1939 65267
