# Panda-class arm (panda.urdf) pressing its tool on a table under Cartesian impedance, then
# sliding 10 cm along it. The table (k_w = 50 kN/m, d = 500 N s/m, mu = 0.3) is 2.3 cm below
# the tool at the start; the target goes 2 cm below the table's surface. Impedance and table
# are then two springs in series along z: at rest the tool presses with
# K_z k_w / (K_z + k_w) delta_d = 500 * 50000 / 50500 * 0.02 = 9.90 N. Sliding, friction
# pulls the tool back with mu f_n (the tool lags the target along y by about mu f_n / K_y).
name: panda_press_impedance
description: "Panda-class arm pressing on a table under Cartesian impedance, then sliding"
sample_time_s: 0.001
duration_s: 5.5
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
    - {xyz_m: [0.4635, 0.0, 0.57], duration_s: 1.0}   # down: 2 cm below the surface
    - {xyz_m: [0.4635, 0.0, 0.57], duration_s: 1.0}   # hold, pressing
    - {xyz_m: [0.4635, 0.10, 0.57], duration_s: 2.0}  # slide 10 cm
controller:
  type: cartesian_impedance
  stiffness: [2000.0, 2000.0, 500.0, 100.0, 100.0, 100.0]
  nullspace_damping: 2.0
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
