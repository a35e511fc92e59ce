# Shadow Dexterous Hand E series, left hand: the right hand mirrored. Shadow's left hand has the
# same joint ranges; only the prefix and the side change (the kinematic mirroring of joint axes is
# the simulator model's business, see backends/mujoco).
name: shadow_e_left
mirror_of: shadow_e_right
side: left
prefix: lh_
