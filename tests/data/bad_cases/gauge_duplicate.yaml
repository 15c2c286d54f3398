# expect-key: euler.gauges[1].name
# expect-line: 12
# expect: gauge 'a' is defined twice
case: {name: bad}
time: {end_time: 1}
euler:
  origin: [0, 0, 0]
  cells: [4, 4, 4]
  h: 0.1
  gauges:
    - {name: a, x: 0.1, y: 0.1}
    - {name: a, x: 0.2, y: 0.1}
