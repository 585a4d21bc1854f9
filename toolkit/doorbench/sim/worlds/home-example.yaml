# The home domain's example world: a hallway with rooms off it, a low ceiling, wooden leaves, a rug, furniture, windows near doors.
# Drawn by doorbench.sim.domains.home(seed=0) (`doorbench simulate --domain home --seed 0`);
# the schema is the office floor's (office.yaml). Edit freely: it is read like any world file.
name: home-0
corridor: {length: 10.58, width: 1.22, height: 2.55}
surfaces: {wall: '#dad2c4', floor: '#96643c', ceiling: '#f0eeea', room_wall: '#b5ab98', room_floor: '#8a6040',
  floor_tile: 0.6, ceiling_tile: 5.0, wall_texture: 0.07, floor_gloss: 0.1, floor_pattern: boards, board_width: 0.112,
  wall_pattern: plaster, grain: 1.0}
lighting:
  ambient: 0.348
  lamp_spacing: 2.6
  falloff: 2.2
  gradient: 0.1
  room: 0.9
  daylight: 1.04
  lamps: []
doors:
- id: D3
  side: left
  x: 7.611
  width: 0.828
  height: 2.01
  case_width: 0.088
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.08
  state: open
  open_angle: 82.0
  hinge: end
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#bd8d5c'
  case_colour: '#aa7f53'
  room_depth: 2.767
- id: D2
  side: right
  x: 3.194
  width: 0.719
  height: 2.007
  case_width: 0.063
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.04
  state: closed
  hinge: end
  leaves: 1
  knob: lever
  knob_height: 1.0
  leaf_colour: '#7d512f'
  case_colour: '#71492a'
  room_depth: 2.608
- id: D1
  side: right
  x: 8.628
  width: 0.797
  height: 2.03
  case_width: 0.077
  post_edges: [double, double]
  lintel_edges: double
  recess: 0.04
  state: open
  open_angle: 81.2
  hinge: end
  leaves: 1
  knob: round
  knob_height: 1.0
  leaf_colour: '#ebebeb'
  case_colour: '#d3d3d3'
  room_depth: 3.082
distractors:
- {id: X1, cls: window, side: left, x: 8.961, y: 0.0, width: 1.06, depth: 0.0, height: 1.17, z0: 0.9,
  colour: '#f2f2ee', facing: 0.0}
- {id: X2, cls: window, side: right, x: 9.893, y: 0.0, width: 0.6, depth: 0.0, height: 1.25, z0: 0.9,
  colour: '#f2f2ee', facing: 0.0}
- {id: X3, cls: furniture, side: right, x: 6.826, y: 0.0, width: 1.33, depth: 0.48, height: 0.82, z0: 0.0,
  colour: '#ad8054', facing: 0.0}
- {id: X4, cls: picture, side: left, x: 1.506, y: 0.0, width: 0.57, depth: 0.0, height: 0.45, z0: 1.33,
  colour: '#7f5253', facing: 0.0, photo: hubble_deep_field}
- {id: X5, cls: picture, side: right, x: 0.792, y: 0.0, width: 0.37, depth: 0.0, height: 0.45, z0: 1.5,
  colour: '#9d2764', facing: 0.0, photo: camera}
- {id: X6, cls: picture, side: left, x: 5.56, y: 0.0, width: 0.58, depth: 0.0, height: 0.45, z0: 1.42,
  colour: '#279e2f', facing: 0.0, photo: astronaut}
- {id: X7, cls: rug, side: left, x: 4.822, y: 0.0, width: 3.24, depth: 0.8, height: 0.012, z0: 0.0, colour: '#444040',
  facing: 0.0}
- {id: X8, cls: person, side: left, x: 8.909, y: 0.186, width: 0.5, depth: 0.3, height: 1.705, z0: 0.0,
  colour: '#bf708e', facing: 124.3}
two_pass_open: []
