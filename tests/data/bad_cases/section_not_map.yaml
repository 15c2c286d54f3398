# expect-key: time
# expect-line: 5
# expect: expected a map of keys (got '3')
case: {name: bad}
time: 3
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
