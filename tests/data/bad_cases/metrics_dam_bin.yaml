# expect-key: metrics.dam.bin
# expect-line: 7
# expect: must be > 0 (got 0)
case: {name: bad}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
metrics: {dam: {x_min: 0, x_max: 1, y_min: 0, y_max: 1, bin: 0}}
