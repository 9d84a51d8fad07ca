belt: 0.5
