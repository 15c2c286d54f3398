# expect-key: euler.gauges[1].x
# expect-line: 10
# expect: the gauge is outside the Euler grid along x
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  gauges: [{name: a, x: 0.1, y: 0.1}, {name: b, x: 0.5, y: 0.1}]
