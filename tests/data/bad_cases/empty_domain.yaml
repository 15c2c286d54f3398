# expect-key: euler
# expect: empty domain
case: {name: bad}
time: {end_time: 1}
