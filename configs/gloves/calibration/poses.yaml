# The guided calibration procedure of `handio calibrate` (as Shadow's sr_cyberglove and
# CyberGlove's own software do it): a sequence of named poses, each held for a moment.
#
# Each pose gives the angle, degrees, every sensor reads in it. Angles are anatomical, in the
# direction the glove's raw value grows for a positive gain: flexions grow as a joint bends,
# abductions as two neighbours spread apart (ThumbAb: the thumb away from the index; across
# the palm it is negative), ThumbRotate as the thumb turns towards the palm, PalmArch as the
# palm cups, WristPitch up (extension), WristYaw towards the thumb. A sensor not named in a
# pose reads 0 there (the flat hand). Calibrations written from these angles have the positive
# slopes that the glove-to-hand map of configs/glove_to_hand/glove_to_shadow.yaml expects.
#
# A sensor needs two poses with different angles to be fitted; every one of the 22 has them.
poses:
  - name: flat
    prompt: "hand flat on the table, fingers straight and together, thumb alongside the index"
    angles: {}
  - name: fist
    prompt: "a tight fist, thumb wrapped over the middle phalanges"
    angles:
      G_ThumbRotate: 30
      G_ThumbMPJ: 30
      G_ThumbIJ: 60
      G_ThumbAb: -30
      G_IndexMPJ: 90
      G_IndexPIJ: 100
      G_IndexDIJ: 70
      G_MiddleMPJ: 90
      G_MiddlePIJ: 100
      G_MiddleDIJ: 70
      G_RingMPJ: 90
      G_RingPIJ: 100
      G_RingDIJ: 70
      G_PinkieMPJ: 90
      G_PinkiePIJ: 100
      G_PinkieDIJ: 70
      G_PalmArch: 20
  - name: thumb_across
    prompt: "fingers straight, thumb tip across the palm to the base of the little finger"
    angles:
      G_ThumbRotate: 60
      G_ThumbMPJ: 20
      G_ThumbIJ: 20
      G_ThumbAb: -60
      G_PalmArch: 40
  - name: spread
    prompt: "fingers straight and spread as wide as they go, thumb out"
    angles:
      G_ThumbAb: 50
      G_MiddleIndexAb: 20
      G_RingMiddleAb: 20
      G_PinkieRingAb: 25
  - name: wrist_up
    prompt: "hand flat, wrist bent up as far as it goes"
    angles: {G_WristPitch: 30}
  - name: wrist_down
    prompt: "hand flat, wrist bent down as far as it goes"
    angles: {G_WristPitch: -40}
  - name: wrist_thumb_side
    prompt: "hand flat, wrist turned towards the thumb as far as it goes"
    angles: {G_WristYaw: 10}
  - name: wrist_little_side
    prompt: "hand flat, wrist turned towards the little finger as far as it goes"
    angles: {G_WristYaw: -30}
