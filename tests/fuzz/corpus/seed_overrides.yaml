#set model.gravity_m_s2.1=2.5
#set controller.kp=[1, 2]
#set links.0.mass=3
name: s
sample_time_s: 0.001
duration_s: 1
model: {type: pendulum, gravity_m_s2: [0, 0, -9.8], links: [{mass: 1}, {mass: 2}]}
controller: {type: pd, kp: 10, kd: 1, on: true}
