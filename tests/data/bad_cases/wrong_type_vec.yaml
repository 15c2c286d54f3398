# expect-key: euler.origin
# expect-line: 7
# expect: expected a list of 3 real numbers
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0]
  cells: [4, 4, 4]
  h: 0.1
