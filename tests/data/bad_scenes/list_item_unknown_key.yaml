targets:
  list:
    - {x: -0.5, diameter: 0.07}
    - {x: -2.0, diameter: 0.04, colour: [1, 0, 0]}
