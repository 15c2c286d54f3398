# expect-key: time.end_time
# expect-line: 5
# expect: must be finite
case: {name: bad}
time: {end_time: .nan}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
