camera:
  width: 848.5
