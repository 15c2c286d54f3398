# expect-key: output.compress
# expect-line: 6
# expect: expected true or false (got 'maybe')
case: {name: bad}
time: {end_time: 1}
output: {compress: maybe}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
