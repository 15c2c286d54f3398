# expect-key: time.end_time
# expect: missing required key
case: {name: bad}
time: {cfl: 0.5}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
