# Disturbance template of bench/suites/ch4-sphere.yaml (format:
# docs/execution.md): the tracked forearm of seed Fig. 4.9 as a sphere of
# 8 cm radius. The path below is an example (`foliate run --disturb` shows
# it: across the cube while the left arm comes down to it, then up and
# away); in the suite every run draws the sphere's path anew from its seed
# (param random_sphere: arm).
spheres:
  - name: arm
    radius: 0.08
    path:
      - {t: 1.0, xyz: [0.55, -0.8, 0.42]}
      - {t: 5.0, xyz: [0.55, 0.4, 0.42]}
      - {t: 7.0, xyz: [0.55, 0.4, 1.6]}
