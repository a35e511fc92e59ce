# Glove-to-Shadow joint map of thesis §6.3.1: the one source of truth for
# both the learner's parameter initialisation (gist.params, handio.learning.load_glove_map) and
# teleoperation, whose 22 x 20 matrix (Shadow's GloveToHandMappings format) is generated from
# these rules at load (backends.cyberglove.handmap.GloveToHandMap.from_rules): actuator A fed
# by channel c of finger F gets M[sensor(F, c)][A] = sign x the glove layout's sign of (F, c).
# `handio teleop --map FILE.txt` still takes a lab's own Shadow-format matrix as it is.
#
# For each finger, its robot actuators in the Shadow hand's actuator order (their count is
# L_joint of Eq. 6.2: TH 5, FF 3, MF 3, RF 3, LF 4), each with:
#   channels: the glove channels of the same finger (v1 DIP, v2 PIP, v3 abduction / thumb
#             rotation, v4 MCP / thumb abduction, signed as the glove layout says) whose raw
#             changes add up to the actuator's initial change; J0 drives J1 + J2 = DIP + PIP.
#   sign:     +1 if the robot joint grows with the glove channels (default), -1 if not.
#   bound:    signed (default; the meta motion fixes the direction, bounds 1*),
#             two_sided (no glove channel decides the direction), fixed (always 0, not searched).
# The four rules of §6.3.1:
#   1. joints at the same place keep their glove channel;
#   2. glove abductions only initialise robot abductions: thumb-index for the thumb, index-middle
#      for FF, 0 for MF, ring-middle for RF, little-ring for LF (the glove layout already feeds
#      each finger's v3 from that pair);
#   3. the thumb-index abduction drives both thumb abduction joints (THJ4 and THJ3);
#   4. LFJ5 (little finger metacarpal) is always 0.
# The values are uncalibrated (only a good start is needed): raw counts become degrees by the
# nominal 8-bit CyberGlove gain of 256 counts over 90 degrees (thesis Chapter 4).
counts_per_degree: 2.8444
fingers:
  TH:
    THJ5: {channels: [v3]}        # thumb rotation sensor
    THJ4: {channels: [v4]}        # rule 3
    THJ3: {channels: [v4]}        # rule 3
    THJ2: {channels: [v2]}        # thumb MCP
    THJ1: {channels: [v1]}        # thumb IP
  FF:
    FFJ4: {channels: [v3]}        # rule 2: index-middle abduction
    FFJ3: {channels: [v4]}
    FFJ0: {channels: [v1, v2]}
  MF:
    MFJ4: {bound: two_sided}      # rule 2: 0 for the middle finger
    MFJ3: {channels: [v4]}
    MFJ0: {channels: [v1, v2]}
  RF:
    RFJ4: {channels: [v3]}        # rule 2: ring-middle abduction
    RFJ3: {channels: [v4]}
    RFJ0: {channels: [v1, v2]}
  LF:
    LFJ5: {bound: fixed}          # rule 4
    LFJ4: {channels: [v3]}        # rule 2: little-ring abduction
    LFJ3: {channels: [v4]}
    LFJ0: {channels: [v1, v2]}
# The wrist: not a finger, so the learner never moves it; teleoperation maps it one to one.
wrist:
  WRJ1: {sensor: G_WristPitch}
  WRJ2: {sensor: G_WristYaw}
