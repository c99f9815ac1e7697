#set model.g.99999999999999999999=2
name: s
sample_time_s: 1
duration_s: 1
model: {type: p, g: [1, 2]}
