# The MuJoCo scenes (mujoco://NAME) and their MJCF files in this folder (backends.mujoco.hand;
# unknown keys are refused). Each scene has a `grasp` keyframe that holds the object.
scenes:
  cylinder: {file: scene_cylinder.xml, description: a 14 x 70 mm rod lying on a stand}
  thin_cylinder: {file: scene_thin_cylinder.xml, description: the cylinder scene with a 12 mm rod}
  screw_cap: {file: scene_screw_cap.xml, description: "a cap on a fixed bottle, hinged (object_angle is its angle)"}
  star_prism: {file: scene_star_prism.xml, description: "a five-pointed star prism, 7 cm across"}
  tea_caddy: {file: scene_tea_caddy.xml, description: a 7 x 7 x 10 cm box}
