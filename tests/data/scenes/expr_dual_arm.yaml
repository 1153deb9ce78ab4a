# The constraint-expression tests and benchmarks (src/foliate/expr): the
# dual-arm robot (robots/dual_iiwa14.urdf) at a table, with time-varying
# frames of both kinds: a conveyor (linear velocity) carrying a tray and a
# turntable (angular velocity, turned and offset) carrying a post and a
# plate. A cube (discrete parallel-gripper grasps) and a can (continuous
# grasp families, one with a limited range). Not a benchmark scene of the
# seed: the ch. 4 scenes come with the controllers.
name: expr_dual_arm

robots:
  - name: dual
    urdf: ../../../robots/dual_iiwa14.urdf
    default_acceleration: 10.0

grippers:
  - name: left_hand
    robot: dual
    link: left_grasp_frame
    touch_links: [left_gripper_finger_left, left_gripper_finger_right]
  - name: right_hand
    robot: dual
    link: right_grasp_frame
    touch_links: [right_gripper_finger_left, right_gripper_finger_right]

frames:
  - name: conveyor
    pose: {xyz: [0.75, -0.7, 0.25]}
    linear_velocity: [0, 0.05, 0]
  - name: turntable
    pose: {xyz: [0.55, 0.65, 0.3], rpy: [0, 0, 0.4]}
    angular_velocity: [0, 0, 0.3]
  - name: shuttle                  # moves and turns: every term of a moving frame
    pose: {xyz: [0.9, 0.2, 0.5], rpy: [0.2, -0.1, 0.3]}
    linear_velocity: [0.02, -0.03, 0.01]
    angular_velocity: [0.1, -0.2, 0.25]

obstacles:
  - name: floor
    shapes:
      - {type: box, size: [3.0, 3.0, 0.02], pose: {xyz: [0, 0, -0.01]}}
  - name: table
    pose: {xyz: [0.7, 0.0, 0.0]}
    shapes:
      - {type: box, size: [0.5, 0.8, 0.3], pose: {xyz: [0, 0, 0.15]}}
  - name: tray
    frame: conveyor
    shapes:
      - {type: box, size: [0.3, 0.3, 0.02], pose: {xyz: [0, 0, -0.01]}}
      - {type: capsule, radius: 0.01, length: 0.3, pose: {xyz: [0.15, 0, 0.01], rpy: [pi/2, 0, 0]}}
  - name: post
    frame: turntable
    pose: {xyz: [0.1, 0.05, 0]}
    shapes:
      - {type: cylinder, radius: 0.03, length: 0.4, pose: {xyz: [0, 0, 0.2]}}
      - {type: sphere, radius: 0.05, pose: {xyz: [0, 0, 0.45]}}
  - name: probe
    frame: shuttle
    shapes:
      - {type: capsule, radius: 0.03, length: 0.2, pose: {xyz: [0, 0, 0.05], rpy: [0.3, 0.2, 0]}}

objects:
  - name: cube
    shapes:
      - {type: box, size: [0.05, 0.05, 0.05]}
    grasps: cube_faces
    faces: cube
    start: {placed: {surface: table, xy: [-0.05, 0.1], yaw: 0.3, face: bottom}}
  - name: can
    shapes:
      - {type: cylinder, radius: 0.03, length: 0.1}
    grasps:
      - name: side
        pose: {rpy: [0, -pi/2, 0]}
        angle: full
      - name: top
        pose: {xyz: [0, 0, 0.02], rpy: [pi, 0, 0]}
        angle_deg: [-90, 90]
    faces:
      - {name: bottom, normal: [0, 0, -1], offset: 0.05}
      - {name: top, normal: [0, 0, 1], offset: 0.05}
    start: {placed: {surface: plate, xy: [-0.05, 0.0], yaw: 0.2, face: bottom}}

surfaces:
  - name: table
    pose: {xyz: [0.7, 0.0, 0.3]}
    obstacle: table
    regions:
      - {name: left, min: [-0.2, 0.0], max: [0.2, 0.35]}
      - {name: right, min: [-0.2, -0.35], max: [0.2, 0.0]}
  - name: tray
    frame: conveyor
    obstacle: tray
    regions:
      - {name: all, min: [-0.12, -0.12], max: [0.12, 0.12]}
  - name: plate
    frame: turntable
    regions:
      - {name: ring, min: [-0.15, -0.15], max: [0.15, 0.15]}

configurations:
  # Both arms bent over the table, grippers pointing down.
  home: {left_iiwa_joint_2: 0.6, left_iiwa_joint_4: -1.3, left_iiwa_joint_6: 1.0,
         right_iiwa_joint_2: 0.6, right_iiwa_joint_4: -1.3, right_iiwa_joint_6: 1.0}

tasks:
  resting:
    start:
      configuration: home
    goal:
      objects:
        cube: {surface: table, region: right}
  holding:
    start:
      configuration: home
      time: 1.5
      objects:
        cube: {grasped: {gripper: left_hand, grasp: top, angle: pi/2}}
        can: {fixed: {frame: shuttle, pose: {xyz: [0.02, 0.01, 0.08], rpy: [0.1, 0.2, 0.3]}}}
    goal:
      objects:
        cube: {surface: tray}
  carried:
    start:
      configuration: home
      time: 0.5
      objects:
        cube: {placed: {surface: tray, xy: [0.02, -0.03], yaw: 0.5, face: bottom}}
        can: {grasped: {gripper: right_hand, grasp: side, angle: 0.7}}
    goal:
      configuration: home
