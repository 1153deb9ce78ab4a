# The graph tests (src/foliate/graph): scenes/ch4-1's dual-arm setup (two
# tables, a 0.05 m cube) with a `constraint_graph` section that declares one
# constraint of every type, a shared one, constraints added to a generated
# mode and a new mode (the cube clamped in a fixture). The syntax is
# docs/constraint-graph.md. Not a benchmark scene.
name: graph_declared

robots:
  - name: dual
    urdf: ../../../robots/dual_iiwa14.urdf
    # robots/iiwa14.limits.yaml, keyed by the dual URDF's prefixed joint names [rad/s^2]
    acceleration_limits:
      left_iiwa_joint_1: 8
      left_iiwa_joint_2: 8
      left_iiwa_joint_3: 10
      left_iiwa_joint_4: 10
      left_iiwa_joint_5: 15
      left_iiwa_joint_6: 15
      left_iiwa_joint_7: 20
      right_iiwa_joint_1: 8
      right_iiwa_joint_2: 8
      right_iiwa_joint_3: 10
      right_iiwa_joint_4: 10
      right_iiwa_joint_5: 15
      right_iiwa_joint_6: 15
      right_iiwa_joint_7: 20

grippers:
  - name: left_hand
    robot: dual
    link: left_grasp_frame  # z: approach, y: closing axis
    touch_links: [left_gripper_finger_left, left_gripper_finger_right]
  - name: right_hand
    robot: dual
    link: right_grasp_frame  # z: approach, y: closing axis
    touch_links: [right_gripper_finger_left, right_gripper_finger_right]

obstacles:
  - name: floor
    shapes:
      - {type: box, size: [3, 3, 0.02], pose: {xyz: [0, 0, -0.01]}}
  # Solid tables from the floor, 0.25 m high.
  - name: right_table
    pose: {xyz: [0.6, -0.465, 0.125]}
    shapes:
      - {type: box, size: [0.6, 0.87, 0.25]}
  - name: left_table
    pose: {xyz: [0.6, 0.465, 0.125]}
    shapes:
      - {type: box, size: [0.6, 0.87, 0.25]}

objects:
  - name: cube
    shapes:
      - {type: box, size: [0.05, 0.05, 0.05]}
    grasps: cube_faces  # six faces, fingers on two opposite faces: quarter turns about the approach
    faces: cube

surfaces:
  - name: right_table
    pose: {xyz: [0.6, -0.465, 0.25]}
    obstacle: right_table
    regions:
      # The right arm reaches all of it.
      - {name: start, min: [-0.1, 0.115], max: [0.04, 0.365]}
  - name: left_table
    pose: {xyz: [0.6, 0.465, 0.25]}
    obstacle: left_table
    regions:
      # The left arm reaches all of it.
      - {name: goal, min: [-0.1, -0.365], max: [0.04, -0.115]}

allowed_collisions:
  - [torso, floor]  # the torso plate stands on the floor

collision:
  segment_resolution: 0.01  # [m] of robot-point displacement per check

configurations:
  # Both arms leaning forward, grippers pointing down above their own table.
  home: {left_iiwa_joint_2: 0.4, left_iiwa_joint_4: -1.5, left_iiwa_joint_6: 1,
         right_iiwa_joint_2: 0.4, right_iiwa_joint_4: -1.5, right_iiwa_joint_6: 1}

tasks:
  start:
    description: "the cube on the right table"
    start:
      configuration: home
      objects:
        cube: {placed: {surface: right_table, xy: [-0.05, 0.315], yaw: 0, face: bottom}}
    goal:
      objects:
        cube: {surface: left_table, region: goal, orientation: any}

constraint_graph:
  constraints:
    look_at_cube:  # the left wrist camera's optical axis (z) at the cube, within 20 degrees
      type: pointing
      frame: {link: left_camera_frame}
      axis: [0, 0, 1]
      target: {object: cube}
      max_angle_deg: 20
    elbows_apart:  # the two elbows at least 5 cm apart
      type: distance
      bodies: [left_iiwa_link_4, right_iiwa_link_4]
      margin: 0.05
      activation: 0.2
    hands_together:  # both grasp frames face to face, 10 cm apart
      type: loop_closure
      frames: [{gripper: left_hand}, {gripper: right_hand, pose: {xyz: [0, 0, 0.1], rpy: [0, pi, 0]}}]
    wrist_range:
      type: joint_range
      joints: {right_iiwa_joint_7: [-1.5, 1.5], right_iiwa_joint_6: [-pi/2, 1.8]}
  shared: [elbows_apart]
  modes:
    - name: cube@right_hand/top  # a generated mode: holding the cube from above, watched by the left camera
      constraints: [look_at_cube, wrist_range]
    - name: cube@fixture  # new: the cube clamped in a fixture in the world
      attachments:
        cube: {fixed: {frame: world}}
      constraints: [hands_together]
      neighbours: [cube@left_hand/top, cube@right_hand/bottom]
