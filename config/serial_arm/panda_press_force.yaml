# Panda-class arm (panda.urdf) pressing 10 N on a table and sliding 10 cm along it under
# hybrid force/motion control. The table (k_w = 50 kN/m, d = 500 N s/m, mu = 0.3) is 2.3 cm
# below the tool at the start. The law approaches under Cartesian impedance, the target
# going to 5 mm above the table, then slowly to 2 cm below its surface. When the tool presses with 1 N (contact_force_n),
# the law switches, without a jump in torque, to PI control of the force along -z, which
# ramps to 10 N over 0.3 s. x, y and the orientation stay under impedance. At rest the
# integral leaves no steady force error. Under impedance alone the springs in series give
# 9.90 N (panda_press_impedance.yaml), and that figure depends on the table's stiffness;
# the force law's 10 N does not. Sliding, friction drags the tool back with mu f_n = 3 N,
# about 1.5 mm behind its target along y; at rest the regularised friction lets it creep
# on towards the target.
name: panda_press_force
description: "Panda-class arm pressing 10 N on a table under force control, then sliding"
sample_time_s: 0.001
duration_s: 6.0
integrator: rk4
model:
  type: serial_arm
  urdf: panda.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
  contact:
    planes:
      - {point_m: [0.0, 0.0, 0.59], normal: [0.0, 0.0, 1.0], stiffness_n_m: 50000.0,
         damping_n_s_m: 500.0, friction: 0.3}
reference:
  type: cartesian_path
  at_s: 0.2
  waypoints:
    - {xyz_m: [0.4635, 0.0, 0.595], duration_s: 1.0}  # down to 5 mm above the table
    - {xyz_m: [0.4635, 0.0, 0.57], duration_s: 1.5}   # on, slowly: 2 cm below the surface
    - {xyz_m: [0.4635, 0.0, 0.57], duration_s: 0.5}   # hold, pressing
    - {xyz_m: [0.4635, 0.10, 0.57], duration_s: 2.0}  # slide 10 cm
controller:
  type: force
  stiffness: [2000.0, 2000.0, 500.0, 100.0, 100.0, 100.0]
  nullspace_damping: 2.0
  force_direction: [0.0, 0.0, -1.0]
  force_n: 10.0
  force_ki: 20.0
  contact_force_n: 1.0
  force_ramp_s: 0.3
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
