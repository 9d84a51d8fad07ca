belt:
  speed: 0.3
? [a, b]
: c
