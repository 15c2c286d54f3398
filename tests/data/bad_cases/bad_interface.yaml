# expect-key: euler.interface
# expect-line: 10
# expect: 'youngs' is not one of: plic, thinc
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  interface: youngs
