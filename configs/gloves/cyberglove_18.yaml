# CyberGlove (I/II), 18 sensors (the CyberGlove III User and Programmer Guide, Appendix C: the 18-sensor order, mask 0x7BBB3F).
#
# The 18-sensor glove has no distal (DIP) sensors on the four fingers, so their v1 is null
# and reads as zero: open/close is then decided by v2 (PIP) alone, as the thesis intends
# (v1 only breaks ties where v2 = 0). Channel meanings and signs as in cyberglove_22.yaml:
#   v1 DIP, v2 PIP, v3 abduction (> 0 towards the thumb side), v4 MCP;
#   thumb: v1 IP, v2 MCP, v3 rotation, v4 thumb-index abduction with the sign flipped.
name: cyberglove_18
raw_bits: 8
sensors:
  - G_ThumbRotate
  - G_ThumbMPJ
  - G_ThumbIJ
  - G_ThumbAb
  - G_IndexMPJ
  - G_IndexPIJ
  - G_MiddleMPJ
  - G_MiddlePIJ
  - G_MiddleIndexAb
  - G_RingMPJ
  - G_RingPIJ
  - G_RingMiddleAb
  - G_PinkieMPJ
  - G_PinkiePIJ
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
    v1: null
    v2: {sensor: G_IndexPIJ, sign: 1}
    v3: {sensor: G_MiddleIndexAb, sign: 1}
    v4: {sensor: G_IndexMPJ, sign: 1}
  MF:
    v1: null
    v2: {sensor: G_MiddlePIJ, sign: 1}
    v3: {sensor: G_MiddleIndexAb, sign: -1}
    v4: {sensor: G_MiddleMPJ, sign: 1}
  RF:
    v1: null
    v2: {sensor: G_RingPIJ, sign: 1}
    v3: {sensor: G_RingMiddleAb, sign: -1}
    v4: {sensor: G_RingMPJ, sign: 1}
  LF:
    v1: null
    v2: {sensor: G_PinkiePIJ, sign: 1}
    v3: {sensor: G_PinkieRingAb, sign: -1}
    v4: {sensor: G_PinkieMPJ, sign: 1}
