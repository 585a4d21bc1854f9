# The office domain's example world: corridors of offices, many with glass fronts (glazing with mullions beside the door).
# Drawn by doorbench.sim.domains.office(seed=0) (`doorbench simulate --domain office --seed 0`);
# the schema is the office floor's (office.yaml). Edit freely: it is read like any world file.
name: office-0
corridor: {length: 23.27, width: 1.86, height: 2.97}
surfaces: {wall: '#cbc7bf', floor: '#8a8780', ceiling: '#e6e6e2', room_wall: '#b5ab98', room_floor: '#6b5d4f',
  floor_tile: 0.6, ceiling_tile: 0.6, wall_texture: 0.07, floor_gloss: 0.3, floor_pattern: terrazzo, board_width: 0.14,
  wall_pattern: plaster, grain: 0.6}
lighting:
  ambient: 0.37
  lamp_spacing: 3.2
  falloff: 2.2
  gradient: 0.25
  room: 0.9
  daylight: 0.69
  lamps: []
doors:
- id: D2
  side: left
  x: 2.156
  width: 0.89
  height: 2.05
  case_width: 0.05
  post_edges: [single, single]
  lintel_edges: single
  recess: 0.15
  state: ajar
  open_angle: 24.3
  hinge: end
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#a0ca73'
  case_colour: '#5b506d'
  room_depth: 3.0
- id: D6
  side: left
  x: 11.126
  width: 0.89
  height: 2.05
  case_width: 0.05
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.05
  state: open
  open_angle: 71.6
  hinge: end
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#cc9a9a'
  case_colour: '#505050'
  room_depth: 3.0
  glazing: 1.727
- id: D9
  side: left
  x: 18.917
  width: 0.89
  height: 2.05
  case_width: 0.05
  post_edges: [double, single]
  lintel_edges: double
  recess: 0.15
  state: open
  open_angle: 102.3
  hinge: end
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#8faaa9'
  case_colour: '#944a9a'
  room_depth: 3.0
- id: D3
  side: right
  x: 2.941
  width: 0.79
  height: 2.05
  case_width: 0.05
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.05
  state: open
  open_angle: 97.2
  hinge: start
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#845bce'
  case_colour: '#646464'
  room_depth: 3.0
  glazing: 1.248
- id: D1
  side: right
  x: 6.77
  width: 0.79
  height: 2.05
  case_width: 0.05
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.05
  state: open
  open_angle: 73.2
  hinge: start
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#5f5f8b'
  case_colour: '#666666'
  room_depth: 3.0
  glazing: 1.317
- id: D4
  side: right
  x: 9.881
  width: 0.89
  height: 2.05
  case_width: 0.05
  post_edges: [single, double]
  lintel_edges: double
  recess: 0.0
  state: open
  open_angle: 103.1
  hinge: start
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#bb6cc2'
  case_colour: '#9d5780'
  room_depth: 3.0
- id: D7
  side: right
  x: 13.724
  width: 0.89
  height: 2.05
  case_width: 0.05
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.05
  state: ajar
  open_angle: 18.0
  hinge: start
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#618295'
  case_colour: '#555555'
  room_depth: 3.0
  glazing: 1.974
- id: D8
  side: right
  x: 17.799
  width: 0.89
  height: 2.05
  case_width: 0.05
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.1
  state: ajar
  open_angle: 41.4
  hinge: start
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#798c93'
  case_colour: '#969750'
  room_depth: 3.0
- id: D5
  side: right
  x: 19.273
  width: 0.79
  height: 2.05
  case_width: 0.05
  post_edges: [double, single]
  lintel_edges: double
  recess: 0.1
  state: closed
  hinge: end
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#70c27a'
  case_colour: '#5b6261'
  room_depth: 3.0
distractors:
- {id: X1, cls: sign, side: right, x: 9.136, y: 0.0, width: 0.2, depth: 0.0, height: 0.2, z0: 1.45, colour: '#e8e8e0',
  facing: 0.0, photo: text}
- {id: X2, cls: sign, side: right, x: 19.968, y: 0.0, width: 0.2, depth: 0.0, height: 0.2, z0: 1.45, colour: '#e8e8e0',
  facing: 0.0, photo: text}
- {id: X3, cls: sign, side: left, x: 18.172, y: 0.0, width: 0.2, depth: 0.0, height: 0.2, z0: 1.45, colour: '#e8e8e0',
  facing: 0.0, photo: text}
- {id: X4, cls: pillar, side: right, x: 21.084, y: 0.0, width: 0.45, depth: 0.3, height: 2.7, z0: 0.0,
  colour: '#9e71c2', facing: 0.0}
- {id: X5, cls: cabinet, side: right, x: 22.113, y: 0.0, width: 0.9, depth: 0.45, height: 1.9, z0: 0.0,
  colour: '#497a90', facing: 0.0}
- {id: X6, cls: poster, side: left, x: 4.593, y: 0.0, width: 0.6, depth: 0.0, height: 0.85, z0: 0.95,
  colour: '#9bba72', facing: 0.0, photo: coffee}
- {id: X7, cls: window, side: start, x: 0.0, y: 0.0, width: 1.46, depth: 0.0, height: 1.4, z0: 0.9, colour: '#e8e8e4',
  facing: 0.0}
- {id: X8, cls: person, side: left, x: 6.447, y: 0.432, width: 0.5, depth: 0.3, height: 1.862, z0: 0.0,
  colour: '#81b89f', facing: 30.3}
- {id: X9, cls: person, side: left, x: 1.695, y: -0.394, width: 0.5, depth: 0.3, height: 1.753, z0: 0.0,
  colour: '#6aac42', facing: -40.7}
- {id: X10, cls: person, side: left, x: 6.921, y: -0.419, width: 0.5, depth: 0.3, height: 1.714, z0: 0.0,
  colour: '#91ad6d', facing: 106.8}
two_pass_open: []
