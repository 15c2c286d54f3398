# expect-key:
# expect: the case file is empty
