# expect-key: euler.cells[1]
# expect-line: 6
# expect: expected an integer (got '4.5')
case: {name: bad}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4.5, 4], h: 0.1}
