# Robotiq 2F-85 with the left finger locked (Pinocchio reduced model) at its open configuration:
# the right finger alone, actuated by its driver and its spring link (mobility 2).
mjcf: ../../shared/models/robotiq_2f85.xml
actuated: [right_driver_joint, right_spring_link_joint]
locked: {left_driver_joint: 0.0, left_coupler_joint: 0.0, left_spring_link_joint: 0.0, left_follower_joint: 0.0}
defaults: {b_max: 2000.0, r: 0.1, epsilon: 0.25}
