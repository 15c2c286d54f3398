# expect-key: euler.cells[0]
# expect-line: 6
# expect: must be >= 1 (got 0)
case: {name: bad}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [0, 4, 4], h: 0.1}
