# expect-key: time.cfl
# expect-line: 5
# expect: must be > 0 and <= 1 (got 1.5)
case: {name: bad}
time: {end_time: 1, cfl: 1.5}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
