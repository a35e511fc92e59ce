# CyberGlove II / III, 22 sensors (the CyberGlove III User and Programmer Guide, Appendix C: the 22-sensor order).
#
# sensors: the names in the order the glove sends them (8-bit `G`/`S` records and the
#   CyberGlove III 16-bit stream both use this order). Names are Shadow's (sr_cyberglove).
# raw_bits: 8 for the classic 8-bit records (1..255). A CyberGlove III streaming 12-bit
#   values (1..4094) uses this same file with `raw_bits: 12` (see cyberglove3_22.yaml).
# fingers: the thesis channels of §3.3.1 per finger:
#   v1 distal-intermediate (DIP), v2 proximal-intermediate (PIP; decides open/close),
#   v3 abduction, v4 metacarpal-proximal (MCP).
#   Thumb: v1 = IP joint, v2 = MCP joint, v3 = the rotation sensor, v4 = the thumb-index
#   abduction with its sign flipped, so that "increasing" points the same way as for the
#   other fingers (thesis §3.3.1).
#   Abduction sensors measure the gap between two neighbouring fingers, not the angle to the
#   palm. The sign is chosen so that v3 > 0 means "towards the thumb side" for every finger:
#   the index-middle gap grows when the index moves towards the thumb (+1), and shrinks when
#   the middle finger does (-1); ring and little read the gap to their thumb-side neighbour (-1).
# To use another glove, copy this file, edit it and pass it as `--glove my_glove.yaml`.
name: cyberglove_22
raw_bits: 8
sensors:
  - G_ThumbRotate
  - G_ThumbMPJ
  - G_ThumbIJ
  - G_ThumbAb
  - G_IndexMPJ
  - G_IndexPIJ
  - G_IndexDIJ
  - G_MiddleMPJ
  - G_MiddlePIJ
  - G_MiddleDIJ
  - G_MiddleIndexAb
  - G_RingMPJ
  - G_RingPIJ
  - G_RingDIJ
  - G_RingMiddleAb
  - G_PinkieMPJ
  - G_PinkiePIJ
  - G_PinkieDIJ
  - G_PinkieRingAb
  - G_PalmArch
  - G_WristPitch
  - G_WristYaw
fingers:
  TH:
    v1: {sensor: G_ThumbIJ, sign: 1}
    v2: {sensor: G_ThumbMPJ, sign: 1}
    v3: {sensor: G_ThumbRotate, sign: 1}
    v4: {sensor: G_ThumbAb, sign: -1}
  FF:
    v1: {sensor: G_IndexDIJ, sign: 1}
    v2: {sensor: G_IndexPIJ, sign: 1}
    v3: {sensor: G_MiddleIndexAb, sign: 1}
    v4: {sensor: G_IndexMPJ, sign: 1}
  MF:
    v1: {sensor: G_MiddleDIJ, sign: 1}
    v2: {sensor: G_MiddlePIJ, sign: 1}
    v3: {sensor: G_MiddleIndexAb, sign: -1}
    v4: {sensor: G_MiddleMPJ, sign: 1}
  RF:
    v1: {sensor: G_RingDIJ, sign: 1}
    v2: {sensor: G_RingPIJ, sign: 1}
    v3: {sensor: G_RingMiddleAb, sign: -1}
    v4: {sensor: G_RingMPJ, sign: 1}
  LF:
    v1: {sensor: G_PinkieDIJ, sign: 1}
    v2: {sensor: G_PinkiePIJ, sign: 1}
    v3: {sensor: G_PinkieRingAb, sign: -1}
    v4: {sensor: G_PinkieMPJ, sign: 1}
