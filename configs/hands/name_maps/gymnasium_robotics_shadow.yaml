# The gymnasium-robotics (OpenAI) Shadow hand MJCF in our names.
# Their joint numbering is shifted by one: their FFJ0 is Shadow FFJ1, their WRJ0 is Shadow WRJ1,
# their THJ4 is Shadow THJ5, their LFJ4 is Shadow LFJ5. theirs = offset + sign * ours (rad).
# Their coupled finger actuator A_xxJ1 drives the middle joint (Shadow J2); a limited tendon
# T_xxJ1c keeps 0.00705 * J0 = 0.00805 * J1 (theirs), so their distal angle is 1.142 times the
# middle one and our J0 = J1 + J2 = 2.142 * (their J1): scale 1 / 2.142 = 0.4669.
# Their thumb flexes about -y (THJ0 range -1.571..0, THJ1 -0.524..0.524): sign -1 for THJ1/THJ2.
model: "gymnasium_robotics:envs/assets/hand/manipulate_block.xml"
object_body: object
object_joint: "object:joint"
keyframe: null
joints:
  rh_WRJ2: {name: "robot0:WRJ1"}
  rh_WRJ1: {name: "robot0:WRJ0"}
  rh_FFJ4: {name: "robot0:FFJ3"}
  rh_FFJ3: {name: "robot0:FFJ2"}
  rh_FFJ2: {name: "robot0:FFJ1"}
  rh_FFJ1: {name: "robot0:FFJ0"}
  rh_MFJ4: {name: "robot0:MFJ3"}
  rh_MFJ3: {name: "robot0:MFJ2"}
  rh_MFJ2: {name: "robot0:MFJ1"}
  rh_MFJ1: {name: "robot0:MFJ0"}
  rh_RFJ4: {name: "robot0:RFJ3"}
  rh_RFJ3: {name: "robot0:RFJ2"}
  rh_RFJ2: {name: "robot0:RFJ1"}
  rh_RFJ1: {name: "robot0:RFJ0"}
  rh_LFJ5: {name: "robot0:LFJ4"}
  rh_LFJ4: {name: "robot0:LFJ3"}
  rh_LFJ3: {name: "robot0:LFJ2"}
  rh_LFJ2: {name: "robot0:LFJ1"}
  rh_LFJ1: {name: "robot0:LFJ0"}
  rh_THJ5: {name: "robot0:THJ4"}
  rh_THJ4: {name: "robot0:THJ3"}
  rh_THJ3: {name: "robot0:THJ2"}
  rh_THJ2: {name: "robot0:THJ1", sign: -1}
  rh_THJ1: {name: "robot0:THJ0", sign: -1}
actuators:
  rh_WRJ2: {name: "robot0:A_WRJ1"}
  rh_WRJ1: {name: "robot0:A_WRJ0"}
  rh_THJ5: {name: "robot0:A_THJ4"}
  rh_THJ4: {name: "robot0:A_THJ3"}
  rh_THJ3: {name: "robot0:A_THJ2"}
  rh_THJ2: {name: "robot0:A_THJ1", scale: -1}
  rh_THJ1: {name: "robot0:A_THJ0", scale: -1}
  rh_FFJ4: {name: "robot0:A_FFJ3"}
  rh_FFJ3: {name: "robot0:A_FFJ2"}
  rh_FFJ0: {name: "robot0:A_FFJ1", scale: 0.4669}
  rh_MFJ4: {name: "robot0:A_MFJ3"}
  rh_MFJ3: {name: "robot0:A_MFJ2"}
  rh_MFJ0: {name: "robot0:A_MFJ1", scale: 0.4669}
  rh_RFJ4: {name: "robot0:A_RFJ3"}
  rh_RFJ3: {name: "robot0:A_RFJ2"}
  rh_RFJ0: {name: "robot0:A_RFJ1", scale: 0.4669}
  rh_LFJ5: {name: "robot0:A_LFJ4"}
  rh_LFJ4: {name: "robot0:A_LFJ3"}
  rh_LFJ3: {name: "robot0:A_LFJ2"}
  rh_LFJ0: {name: "robot0:A_LFJ1", scale: 0.4669}
tips:
  TH: ["robot0:C_thdistal"]
  FF: ["robot0:C_ffdistal"]
  MF: ["robot0:C_mfdistal"]
  RF: ["robot0:C_rfdistal"]
  LF: ["robot0:C_lfdistal"]
