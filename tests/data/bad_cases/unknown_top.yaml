# expect-key: outptu
# expect-line: 7
# expect: unknown key
case: {name: bad}
time: {end_time: 1}
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
outptu: {dir: x}
