# A trestle stool whose two side frames are built alike ("2x" steps), in the style of flat-pack manuals:
#   1 2x: a rail, two legs and two screws (a side frame; drawn once, built twice: case a)
#   2 2x: a brace and two dowels onto a side frame (drawn on one, done on each: case b)
#   3 the seat (upside down) takes both side frames, four bolts
#   4 2x: two glides onto the leg ends of one side (done again on the other side: case c)
#   5 turn it over
# Frame of a side frame: the rail's underside is z=0 (a box stands on z=0), its length along y, the legs hang
# down -z.
# Frame of the seat: its underside is z=0, the frames stand on it (-z) when it lies upside down.
product: trestle-stool
steps_per_page: 2
parts:
  seat:
    role: body
    rank: 6
    hand: gripper
    shape:
      - {kind: slab, size: [420, 320, 22], radius: 30, at: [0, 0, 11]}
  rail:
    role: body
    rank: 5
    hand: gripper
    shape:
      - {kind: box, size: [34, 200, 56]}
  leg:
    role: body
    rank: 4
    hand: gripper
    shape:
      - {kind: box, size: [36, 36, 440], at: [0, 0, -384]}
  brace:
    role: body
    rank: 3
    hand: gripper
    shape:
      - {kind: box, size: [26, 200, 30]}
  screw:
    role: fastener
    rank: 3
    hand: screwdriver
    scale: 1.6
    article: "118331"
    shape:
      - {kind: screw, diameter: 5, length: 40, head: pan, head_diameter: 10, head_height: 4, tip: pointed}
  dowel:
    role: fastener
    rank: 2
    hand: gripper
    scale: 1.6
    article: "101350"
    shape:
      - {kind: dowel, diameter: 8, length: 30}
  bolt:
    role: fastener
    rank: 2
    hand: hex_key
    scale: 1.5
    article: "102533"
    shape:
      - {kind: screw, diameter: 6, length: 50, head: socket, head_diameter: 10, head_height: 6, tip: flat}
  glide:
    role: fastener
    rank: 1
    hand: gripper
    scale: 1.6
    article: "109571"
    shape:
      - {kind: cylinder, radius: 19, height: 8, chamfer: 2, at: [0, 0, -8]}
actions:
  - {main: "*", part: "*", motion: place}
  - {main: rail, part: leg, motion: insert}
  - {main: "*", part: screw, motion: screw}
  - {main: "*", part: dowel, motion: insert}
  - {main: "*", part: bolt, motion: screw}
  - {main: "*", part: glide, motion: press}
steps:
  - main: rail
    repeat: 2
    pose: [0, 0, 0]
    view: [-62, 22]
    add:
      - {part: leg, at: [[0, 118, 0], [0, -118, 0]], explode: [0, 0, -150]}
      - {part: screw, at: [0, 136, 28], rot: [-90, 0, 0], backoff: 70}
      - {part: screw, at: [0, -136, 28], rot: [90, 0, 0], backoff: 70}
  - main: rail
    repeat: 2
    view: [-58, 24]
    add:
      - {part: brace, at: [0, 0, -320], explode: [220, 0, 0]}
      - {part: dowel, at: [0, 112, -305], rot: [-90, 0, 0], explode: [220, 0, 0], backoff: 80}
      - {part: dowel, at: [0, -112, -305], rot: [90, 0, 0], explode: [220, 0, 0], backoff: 80}
  - main: seat
    pose: [180, 0, 0]
    view: [-50, 26]
    add:
      - {assembly: rail, at: [150, 0, -56], explode: [0, 0, -140]}
      - {assembly: rail, at: [-150, 0, -56], explode: [0, 0, -140]}
      - {part: bolt, at: [[150, 60, -56], [150, -60, -56], [-150, 60, -56], [-150, -60, -56]], rot: [180, 0, 0],
         backoff: 70}
  - main: seat
    repeat: 2
    pose: [180, 0, 0]
    view: [-40, 30]
    add:
      - {part: glide, at: [[150, 118, -440], [150, -118, -440]], explode: [0, 0, -60]}
  - main: seat
    view: [-55, 18]
    turn: true
