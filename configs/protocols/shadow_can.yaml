# Bus configurations of handio's Shadow hand CAN protocol (frames: shadow_hand.dbc).
#
# One host cycle = the host's command image (frames in host_frames order, the last one closes
# it) and the hand's status image (hand_frames order; the last one carries the cycle echo).
# Bus load, worst-case bit stuffing (backends.shadow_can.protocol.bus_load; the heartbeat at
# 10 Hz included), against the 70 % ceiling:
#
#   configuration   bit rates                        per cycle           250 Hz   500 Hz   1 kHz   max rate <= 70 %
#   classic         1 Mbit/s, 8-byte frames          2380 bits, 18 fr.   59.6 %  119.1 %  238.1 %    293 Hz
#   fd (default)    1 Mbit/s arb. + 5 Mbit/s data    442.4 us, 3 frames  11.2 %   22.3 %   44.4 %   1579 Hz
#   fd, 2 Mbit/s    data_bitrate: 2000000            957.5 us, 3 frames  24.1 %   48.0 %   95.9 %    729 Hz
#
# A full classic cycle (20 targets, 24 joint readings, five fingertips, one motor's status)
# needs 2380 bits, so 1 kHz does not fit a 1 Mbit/s classic bus: the classic configuration
# runs at 250 Hz. CAN FD carries the same signals in three frames and runs Shadow's 1 kHz.
# socketcand (and so handio's loopback vcan-server) carries classic frames only: use
# bus=classic there.
default_bus: fd
buses:
  classic:
    fd: false
    bitrate: 1000000
    rate_hz: 250
    host_frames: [Targets0, Targets1, Targets2, Targets3, Targets4, Sync]
    hand_frames: [JointSensors0, JointSensors1, JointSensors2, JointSensors3, JointSensors4,
                  Tactile0, Tactile1, Tactile2, Tactile3, Tactile4, MotorStatus, CycleStatus]
  fd:
    fd: true
    bitrate: 1000000
    data_bitrate: 5000000
    rate_hz: 1000
    host_frames: [CommandFD]
    hand_frames: [TactileFD, StatusFD]
# Motor slot (the DBC's Motor00..Motor19) -> actuator: Shadow's rh_E_v3 mapping. Other hand
# revisions permute it; override this file (HANDIO_CONFIG_DIR) rather than the code.
motor_map: [FFJ0, FFJ3, FFJ4, MFJ0, LFJ5, THJ2, THJ1, THJ3, WRJ2, THJ4,
            LFJ3, MFJ3, LFJ0, MFJ4, LFJ4, RFJ0, RFJ3, RFJ4, WRJ1, THJ5]
# Joint sensor channel (JointRaw00..JointRaw23) -> joint: the palm's sensors[] order, with
# THJ5 and WRJ1 as one (already averaged A/B) channel each.
sensor_channels: [FFJ1, FFJ2, FFJ3, FFJ4, MFJ1, MFJ2, MFJ3, MFJ4, RFJ1, RFJ2, RFJ3, RFJ4,
                  LFJ1, LFJ2, LFJ3, LFJ4, LFJ5, THJ1, THJ2, THJ3, THJ4, THJ5, WRJ1, WRJ2]
# Fingertips in tactile frame order (Tactile0..4, and the DBC's FF_/MF_/... prefixes).
tactile_tips: [FF, MF, RF, LF, TH]
tactile_electrodes: 19
