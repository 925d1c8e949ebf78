# Built-in "simple" world, after the paper's section 5 / Figure 1: the robot starts in the lower
# left corner, the goal is a square in the upper right corner, gray circles are obstacles.
# A few obstacles; a straight free line from start to goal exists, but obstacles lie beside it
# within sonar range.
name: simple
description: "paper section 5: simple environment (few obstacles, the straight way is free)"
arena: {width: 10.0, height: 10.0}
start: {x: 1.0, y: 1.0, heading: 45.0}
goal: {x: 9.0, y: 9.0, half_size: 0.3}
circles:
  - {x: 3.0, y: 4.4, r: 0.6}
  - {x: 4.6, y: 2.6, r: 0.5}
  - {x: 7.8, y: 5.6, r: 0.7}
  - {x: 5.4, y: 7.6, r: 0.6}
  - {x: 2.0, y: 7.6, r: 0.5}
  - {x: 8.0, y: 2.0, r: 0.6}
walls: []
