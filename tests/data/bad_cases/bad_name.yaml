# expect-key: case.name
# expect-line: 4
# expect: may contain only letters, digits
case: {name: my run}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
