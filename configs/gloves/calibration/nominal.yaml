# Nominal CyberGlove calibration, Shadow's YAML format (sr_cyberglove_config
# calibrations/*.yaml; Shadow's sr_cyberglove_config).
#
# Each entry: [sensor name, [[normalised raw, degrees], ...]], >= 2 points, raw normalised
# as (v - 1) / 254 (8-bit records) or (v - 1) / 4094 (CyberGlove III). Values between points
# are interpolated and values outside are extrapolated linearly (no clamping), then turned
# into radians.
#
# NOT a measured calibration: every sensor maps raw 0.2..0.8 linearly onto a typical range
# of the Shadow joint it feeds (flexions 0..90 deg, abductions -20..20 deg, thumb and wrist
# per their joint ranges). Calibrate a real glove with `handio calibrate --glove URL --out
# cal.yaml` (guided poses, a fitted line per sensor, a quality report), then pass --cal cal.yaml.
cyberglove_calibration:
  - [G_ThumbRotate, [[0.2, -30.0], [0.8, 30.0]]]
  - [G_ThumbMPJ, [[0.2, -20.0], [0.8, 40.0]]]
  - [G_ThumbIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_ThumbAb, [[0.2, 0.0], [0.8, 70.0]]]
  - [G_IndexMPJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_IndexPIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_IndexDIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_MiddleMPJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_MiddlePIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_MiddleDIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_MiddleIndexAb, [[0.2, -20.0], [0.8, 20.0]]]
  - [G_RingMPJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_RingPIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_RingDIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_RingMiddleAb, [[0.2, -20.0], [0.8, 20.0]]]
  - [G_PinkieMPJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_PinkiePIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_PinkieDIJ, [[0.2, 0.0], [0.8, 90.0]]]
  - [G_PinkieRingAb, [[0.2, -20.0], [0.8, 20.0]]]
  - [G_PalmArch, [[0.2, 0.0], [0.8, 45.0]]]
  - [G_WristPitch, [[0.2, -40.0], [0.8, 28.0]]]
  - [G_WristYaw, [[0.2, -30.0], [0.8, 10.0]]]
