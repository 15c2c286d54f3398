# expect-key:
# expect-line: 6
# expect: YAML syntax error
case: {name: bad}
time: {end_time: 1
euler: [
