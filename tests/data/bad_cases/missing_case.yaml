# expect-key: case
# expect: missing required key
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
