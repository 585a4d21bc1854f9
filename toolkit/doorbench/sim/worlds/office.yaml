# The default office floor: a 28 m corridor, 2 m wide (Lee's hallway; GVG path on the midline),
# doors on both sides: 790/890 mm standard doors and narrower assist doors (Lee §2, §4.3),
# double doors, varied recess and case contrast, some single-edged cases, and distractors of
# every class Posada §4 names (pillars, cabinets, shelves, frames; people in front of doors).
#
# Schema (doorbench.sim.world; lengths m, angles deg, colours "#rrggbb"; every field optional
# except ids; a bad field fails with "<file>: doors[3].width: expected ..."):
#   corridor: length, width, height            the corridor runs along +x from x = 0
#   surfaces: wall floor ceiling room_wall room_floor (colours), floor_tile, ceiling_tile,
#             wall_texture (noise amplitude), floor_gloss (lamp reflections), floor_pattern
#             (tiles|boards|boards-across|terrazzo), board_width, wall_pattern (plaster|brick),
#             grain (real wood grain on leaves and furniture, 0..1)
#   lighting: ambient, lamp_spacing, falloff, gradient (dimmer towards the end), room,
#             daylight (sun through the corridor's windows, 0 none),
#             lamps: [{x, y, length, width, intensity}]  (default: a row every lamp_spacing)
#   doors:    id, side (left = +y | right), x (centre), width (clear opening), height (lintel),
#             case_width, post_edges [double|single, double|single] (posts ordered by x),
#             lintel_edges, recess, state (closed|open|ajar), open_angle, hinge (start|end),
#             leaves (1|2), knob (lever|round|none), knob_height, leaf_colour, case_colour,
#             room_depth, glazing (m of glass front beside the hinge post, with mullions)
#   distractors: id, cls (pillar|cabinet|shelf|picture|poster|window|person, and the
#             confusers furniture|rug|sign|handrail|equipment), side (left|right;
#             start|end for pictures/posters/windows/signs), x (along the wall), y (people,
#             equipment, rugs: these stand at x, y), width, depth, height (a rug's <= 0.05),
#             z0 (bottom of wall-mounted ones and handrails), colour, facing
#   two_pass_open: door ids opened for the second pass of the two-pass scenario (Lee §4.3)
#   rooms:    id, side (left|right), x0, x1 (along the corridor), depth (from the corridor's
#             wall plane), height (ceiling; default the corridor's), wall (thickness of the wall
#             to the corridor, more than its doors' recess), windows (0..3; default drawn),
#             furnished (true|false); a room holds the doors in its stretch of wall (case and
#             glazing included), and a door
#             no listed room holds gets a furnished office of its own (room_depth behind its
#             leaf, up to halfway to its neighbours), as every door of this floor does
name: office
corridor: {length: 28.0, width: 2.0, height: 2.7}
surfaces: {wall: "#dcd6ca", floor: "#8d8a83", ceiling: "#e8e8e4", room_wall: "#b8ad99",
           room_floor: "#6b5d4f", floor_tile: 0.6, ceiling_tile: 0.6, wall_texture: 0.07,
           floor_gloss: 0.25}
lighting: {ambient: 0.42, lamp_spacing: 3.2, falloff: 2.2, gradient: 0.25, room: 0.9}
doors:
  # left wall (y = +1)
  - {id: D1, side: left, x: 2.5, width: 0.89, recess: 0.15, case_colour: "#5c5852", leaf_colour: "#a47a52"}
  - {id: D2, side: left, x: 6.0, width: 0.79, recess: 0.0, state: open, case_colour: "#4a4e55",
     leaf_colour: "#c9c3b4", hinge: end}
  - {id: D3, side: left, x: 10.5, width: 1.6, leaves: 2, recess: 0.12, case_colour: "#3d3f44",
     leaf_colour: "#8f6a48"}
  - {id: D4, side: left, x: 15.0, width: 0.65, recess: 0.16, post_edges: [single, single],
     lintel_edges: double, state: ajar, case_colour: "#64605a", leaf_colour: "#b08a60"}
  - {id: D5, side: left, x: 19.5, width: 0.89, recess: 0.10, case_colour: "#cdc7bb",
     leaf_colour: "#c4b8a2", knob: round}
  - {id: D6, side: left, x: 24.5, width: 0.79, recess: 0.0, post_edges: [single, double],
     lintel_edges: single, state: open, case_colour: "#575a5e", leaf_colour: "#9c7550"}
  # right wall (y = -1)
  - {id: D7, side: right, x: 4.0, width: 0.79, recess: 0.12, case_colour: "#55524d",
     leaf_colour: "#a07650"}
  - {id: D8, side: right, x: 8.5, width: 0.89, recess: 0.0, post_edges: [single, single],
     lintel_edges: single, case_colour: "#dcd6ca", leaf_colour: "#7d8a96"}
  - {id: D9, side: right, x: 13.0, width: 0.89, recess: 0.18, state: ajar, open_angle: 35,
     case_colour: "#4f4b46", leaf_colour: "#a98058", hinge: end}
  - {id: D10, side: right, x: 17.5, width: 1.5, leaves: 2, recess: 0.0, state: open,
     case_colour: "#6a6e73", leaf_colour: "#d0cab8"}
  - {id: D11, side: right, x: 22.0, width: 0.6, recess: 0.10, case_colour: "#5a5650",
     leaf_colour: "#b3916b", knob: round}
  - {id: D12, side: right, x: 26.0, width: 0.89, recess: 0.12, post_edges: [double, single],
     case_colour: "#c3bdb1", leaf_colour: "#a27b55"}
distractors:
  - {id: X1, cls: pillar, side: right, x: 14.0, width: 0.45, depth: 0.3, height: 2.7, colour: "#c9c5bd"}
  - {id: X2, cls: cabinet, side: left, x: 8.3, width: 0.9, depth: 0.45, height: 1.9, colour: "#7c8289"}
  - {id: X3, cls: shelf, side: right, x: 20.0, width: 1.0, depth: 0.35, height: 1.8, colour: "#8a6a4a"}
  - {id: X4, cls: picture, side: left, x: 12.8, width: 0.6, height: 0.45, z0: 1.35, colour: "#4a3a2a"}
  - {id: X5, cls: poster, side: right, x: 6.2, width: 0.6, height: 0.85, z0: 0.95, colour: "#f0f0ea"}
  - {id: X6, cls: window, side: left, x: 22.0, width: 1.2, height: 1.0, z0: 1.0, colour: "#9a9ea3"}
  - {id: X7, cls: person, x: 4.0, y: -0.55, height: 1.75, width: 0.45, colour: "#2f4f7f", facing: 90}
  - {id: X8, cls: window, side: end, x: 0.0, width: 1.4, height: 1.3, z0: 0.9, colour: "#d0d0d0"}
  - {id: X9, cls: person, x: 17.0, y: 0.45, height: 1.8, width: 0.45, colour: "#7a2f2f", facing: 180}
  - {id: X10, cls: cabinet, side: right, x: 27.1, width: 0.8, depth: 0.4, height: 1.4, colour: "#a8a49a"}
  - {id: X11, cls: poster, side: left, x: 4.25, width: 0.5, height: 0.7, z0: 1.05, colour: "#f4f1e6"}
  - {id: X12, cls: picture, side: right, x: 10.7, width: 0.7, height: 0.5, z0: 1.3, colour: "#6b4a2a"}
  - {id: X13, cls: shelf, side: left, x: 17.2, width: 0.9, depth: 0.3, height: 2.0, colour: "#5a5a5e"}
  - {id: X14, cls: person, x: 14.72, y: 0.55, height: 1.7, width: 0.42, colour: "#3f6f3f", facing: -60}
two_pass_open: [D1, D5, D8, D11]
