# expect-key: time.end_time
# expect-line: 5
# expect: expected a real number (got 'soon')
case: {name: bad}
time: {end_time: soon}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
