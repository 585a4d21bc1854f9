# The lab domain's example world: a wide laboratory / hospital corridor: wide double doors, handrails, signs, trolleys.
# Drawn by doorbench.sim.domains.lab(seed=0) (`doorbench simulate --domain lab --seed 0`);
# the schema is the office floor's (office.yaml). Edit freely: it is read like any world file.
name: lab-0
corridor: {length: 31.67, width: 2.51, height: 2.94}
surfaces: {wall: '#e5e7e5', floor: '#9fa5a0', ceiling: '#e6e6e2', room_wall: '#b5ab98', room_floor: '#6b5d4f',
  floor_tile: 0.5, ceiling_tile: 0.6, wall_texture: 0.07, floor_gloss: 0.45, floor_pattern: terrazzo,
  board_width: 0.14, wall_pattern: plaster, grain: 0.0}
lighting:
  ambient: 0.509
  lamp_spacing: 2.8
  falloff: 2.2
  gradient: 0.25
  room: 0.9
  daylight: 0.52
  lamps: []
doors:
- id: D6
  side: left
  x: 2.681
  width: 1.601
  height: 2.176
  case_width: 0.075
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.0
  state: ajar
  open_angle: 39.0
  hinge: end
  leaves: 2
  knob: lever
  knob_height: 1.0
  leaf_colour: '#a99895'
  case_colour: '#707070'
  room_depth: 3.0
- id: D4
  side: left
  x: 12.691
  width: 0.941
  height: 2.064
  case_width: 0.08
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.0
  state: closed
  hinge: end
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#bec498'
  case_colour: '#a9a9a9'
  room_depth: 3.0
- id: D1
  side: right
  x: 8.08
  width: 1.633
  height: 2.163
  case_width: 0.08
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.0
  state: open
  open_angle: 84.2
  hinge: end
  leaves: 2
  knob: lever
  knob_height: 1.0
  leaf_colour: '#d4a7dc'
  case_colour: '#666666'
  room_depth: 3.0
- id: D5
  side: right
  x: 12.726
  width: 1.039
  height: 2.141
  case_width: 0.068
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.0
  state: closed
  hinge: end
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#96b1ae'
  case_colour: '#818181'
  room_depth: 3.0
- id: D7
  side: right
  x: 16.152
  width: 1.742
  height: 2.079
  case_width: 0.063
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.1
  state: open
  open_angle: 77.0
  hinge: end
  leaves: 2
  knob: lever
  knob_height: 1.0
  leaf_colour: '#b8cad9'
  case_colour: '#666666'
  room_depth: 3.0
- id: D3
  side: right
  x: 24.337
  width: 1.807
  height: 2.172
  case_width: 0.052
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.1
  state: closed
  hinge: start
  leaves: 2
  knob: lever
  knob_height: 1.0
  leaf_colour: '#b6c4ce'
  case_colour: '#a5a5a5'
  room_depth: 3.0
- id: D2
  side: right
  x: 28.21
  width: 2.111
  height: 2.064
  case_width: 0.068
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.0
  state: open
  open_angle: 74.4
  hinge: start
  leaves: 2
  knob: lever
  knob_height: 1.0
  leaf_colour: '#93a383'
  case_colour: '#5a5a5a'
  room_depth: 3.0
distractors:
- {id: X1, cls: sign, side: right, x: 9.246, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#d9df26',
  facing: 0.0, photo: page}
- {id: X2, cls: sign, side: right, x: 29.604, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#becc64',
  facing: 0.0, photo: page}
- {id: X3, cls: sign, side: right, x: 25.562, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#4021a8',
  facing: 0.0, photo: page}
- {id: X4, cls: sign, side: left, x: 13.511, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#b83ad2',
  facing: 0.0, photo: page}
- {id: X5, cls: sign, side: right, x: 13.584, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#7f3eaa',
  facing: 0.0, photo: page}
- {id: X6, cls: sign, side: left, x: 1.536, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#dd967e',
  facing: 0.0, photo: page}
- {id: X7, cls: sign, side: right, x: 17.356, y: 0.0, width: 0.3, depth: 0.0, height: 0.2, z0: 1.5, colour: '#9adcaa',
  facing: 0.0, photo: page}
- {id: X8, cls: handrail, side: left, x: 7.849, y: 0.0, width: 8.284, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X9, cls: handrail, side: left, x: 22.465, y: 0.0, width: 17.308, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X10, cls: handrail, side: right, x: 3.792, y: 0.0, width: 6.484, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X11, cls: handrail, side: right, x: 10.767, y: 0.0, width: 2.442, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X12, cls: handrail, side: right, x: 14.476, y: 0.0, width: 1.185, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X13, cls: handrail, side: right, x: 20.444, y: 0.0, width: 5.576, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X14, cls: handrail, side: right, x: 26.399, y: 0.0, width: 1.073, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X15, cls: handrail, side: right, x: 30.511, y: 0.0, width: 1.216, depth: 0.08, height: 0.05, z0: 0.9,
  colour: '#b8bcc0', facing: 0.0}
- {id: X16, cls: equipment, side: left, x: 12.214, y: 0.873, width: 0.55, depth: 0.41, height: 0.96, z0: 0.0,
  colour: '#9a979f', facing: 0.0}
- {id: X17, cls: equipment, side: left, x: 25.363, y: -0.839, width: 0.54, depth: 0.48, height: 0.93,
  z0: 0.0, colour: '#978385', facing: 0.0}
- {id: X18, cls: equipment, side: left, x: 7.059, y: 0.876, width: 0.52, depth: 0.4, height: 1.27, z0: 0.0,
  colour: '#94df82', facing: 0.0}
- {id: X19, cls: equipment, side: left, x: 7.258, y: 0.813, width: 0.53, depth: 0.53, height: 1.2, z0: 0.0,
  colour: '#7a8adc', facing: 0.0}
- {id: X20, cls: cabinet, side: left, x: 6.715, y: 0.0, width: 0.9, depth: 0.35, height: 1.9, z0: 0.0,
  colour: '#9aa0a6', facing: 0.0}
- {id: X21, cls: window, side: end, x: 0.0, y: 0.0, width: 1.6, depth: 0.0, height: 1.4, z0: 0.9, colour: '#e8e8e4',
  facing: 0.0}
- {id: X22, cls: person, side: left, x: 26.402, y: -0.544, width: 0.5, depth: 0.3, height: 1.645, z0: 0.0,
  colour: '#367a40', facing: -102.1}
- {id: X23, cls: person, side: left, x: 26.998, y: -0.558, width: 0.5, depth: 0.3, height: 1.689, z0: 0.0,
  colour: '#9b9890', facing: 99.7}
two_pass_open: [D5, D3]
