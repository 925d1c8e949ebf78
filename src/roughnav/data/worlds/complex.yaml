# Built-in "complex" world, after the paper's section 5: more and denser obstacles than
# "simple", and no straight free line from the start to the goal (obstacles sit on the
# diagonal), so the robot has to go round them. Same start and goal as "simple".
name: complex
description: "paper section 5: complex environment (dense obstacles, no straight free line)"
arena: {width: 10.0, height: 10.0}
start: {x: 1.0, y: 1.0, heading: 45.0}
goal: {x: 9.0, y: 9.0, half_size: 0.3}
circles:
  - {x: 2.6, y: 2.8, r: 0.55}
  - {x: 4.2, y: 1.6, r: 0.5}
  - {x: 1.6, y: 4.6, r: 0.5}
  - {x: 4.1, y: 4.0, r: 0.6}
  - {x: 5.6, y: 2.9, r: 0.45}
  - {x: 3.0, y: 6.0, r: 0.55}
  - {x: 5.2, y: 5.6, r: 0.6}
  - {x: 7.0, y: 4.2, r: 0.55}
  - {x: 6.6, y: 6.9, r: 0.5}
  - {x: 4.4, y: 7.6, r: 0.5}
  - {x: 8.2, y: 6.0, r: 0.45}
  - {x: 7.6, y: 8.0, r: 0.5}
  - {x: 1.8, y: 8.2, r: 0.5}
  - {x: 8.4, y: 2.2, r: 0.55}
  - {x: 6.2, y: 1.2, r: 0.4}
  - {x: 2.8, y: 8.9, r: 0.35}
  - {x: 9.0, y: 4.2, r: 0.35}
  - {x: 5.9, y: 8.9, r: 0.4}
walls:
  - {x1: 6.2, y1: 5.2, x2: 7.4, y2: 5.6}
  - {x1: 3.4, y1: 3.2, x2: 3.2, y2: 4.8}
