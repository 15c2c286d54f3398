# expect-key: euler.boundaries.x_min
# expect-line: 6
# expect: 'wal' is not one of: wall, open, sponge
case: {name: bad}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1, boundaries: {x_min: wal}}
