# expect-key: metrics.wave.splash_zone
# expect-line: 7
# expect: x_min must be below x_max and y_min below y_max
case: {name: bad}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
metrics: {wave: {splash_zone: {x_min: 0.3, x_max: 0.1, y_min: 0, y_max: 0.4}}}
