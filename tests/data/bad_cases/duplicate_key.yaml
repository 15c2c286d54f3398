# expect-key: time.end_time
# expect-line: 7
# expect: key given twice
case: {name: bad}
time:
  end_time: 1
  end_time: 2
euler: {origin: [0, 0, 0], cells: [4, 4, 4], h: 0.1}
