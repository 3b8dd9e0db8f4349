# A small bookshelf in four steps:
#   1 left side (lying) + 6 dowels (inset: a dowel)   2 top, bottom and shelf onto the dowels
#   3 right side + 6 screws (inset: a screw)          4 turned over: back panel + 8 nails (inset: a nail)
# Frame: the left side's inner face is x=0, its front edge y=-150, its foot z=0.
product: bookshelf
steps_per_page: 2
parts:
  left_side:
    role: body
    rank: 6
    hand: gripper
    shape:
      - {kind: box, size: [18, 300, 900], at: [-9, 0, 0]}
      - {kind: hole, radius: 5, at: [0, -80, 891], rot: [0, 90, 0]}
      - {kind: hole, radius: 5, at: [0, 80, 891], rot: [0, 90, 0]}
      - {kind: hole, radius: 5, at: [0, -80, 459], rot: [0, 90, 0]}
      - {kind: hole, radius: 5, at: [0, 80, 459], rot: [0, 90, 0]}
      - {kind: hole, radius: 5, at: [0, -80, 49], rot: [0, 90, 0]}
      - {kind: hole, radius: 5, at: [0, 80, 49], rot: [0, 90, 0]}
  right_side:
    role: body
    rank: 5
    hand: gripper
    shape:
      - {kind: box, size: [18, 300, 900], at: [573, 0, 0]}
      - {kind: hole, radius: 3.5, at: [582, -80, 891], rot: [0, 90, 0]}
      - {kind: hole, radius: 3.5, at: [582, 80, 891], rot: [0, 90, 0]}
      - {kind: hole, radius: 3.5, at: [582, -80, 459], rot: [0, 90, 0]}
      - {kind: hole, radius: 3.5, at: [582, 80, 459], rot: [0, 90, 0]}
      - {kind: hole, radius: 3.5, at: [582, -80, 49], rot: [0, 90, 0]}
      - {kind: hole, radius: 3.5, at: [582, 80, 49], rot: [0, 90, 0]}
  top:
    role: body
    rank: 4
    hand: gripper
    shape:
      - {kind: box, size: [564, 300, 18], at: [282, 0, 882]}
  bottom:
    role: body
    rank: 4
    hand: gripper
    shape:
      - {kind: box, size: [564, 300, 18], at: [282, 0, 40]}
      - {kind: box, size: [564, 18, 40], at: [282, -141, 0]}
  shelf:
    role: body
    rank: 3
    hand: gripper
    shape:
      - {kind: box, size: [564, 280, 18], at: [282, -10, 450]}
  back_panel:
    role: body
    rank: 2
    hand: gripper
    shape:
      - {kind: box, size: [600, 4, 900], at: [282, 152, 0]}
  dowel:
    role: fastener
    rank: 3
    hand: gripper
    scale: 1.5
    shape:
      - {kind: dowel, diameter: 8, length: 30}
  screw:
    role: fastener
    rank: 2
    hand: screwdriver
    scale: 1.5
    shape:
      - {kind: screw, diameter: 5, length: 40, head: flat, head_diameter: 10, head_height: 3.5, tip: pointed}
  nail:
    role: fastener
    rank: 1
    hand: hammer
    scale: 1.6
    shape:
      - {kind: nail, diameter: 2, length: 22, head_diameter: 5.5}
actions:
  - {main: left_side, part: "*", motion: place}
  - {main: "*", part: dowel, motion: insert}
  - {main: "*", part: screw, motion: screw}
  - {main: "*", part: nail, motion: nail}
steps:
  - main: left_side
    pose: [0, -90, 0]
    view: [-60, 40]
    add:
      - part: dowel
        at: [[-15, -80, 891], [-15, 80, 891], [-15, -80, 459], [-15, 80, 459], [-15, -80, 49], [-15, 80, 49]]
        rot: [0, 90, 0]
        backoff: 60
    inset: dowel
  - main: left_side
    pose: [0, -90, 0]
    view: [-60, 34]
    add:
      - {part: top, explode: [160, 0, 60]}
      - {part: bottom, explode: [160, 0, -60]}
      - {part: shelf, explode: [160, 0, 0]}
  - main: left_side
    pose: [0, -90, 0]
    view: [-55, 30]
    add:
      - {part: right_side, explode: [220, 0, 0]}
      - part: screw
        at: [[582, -80, 891], [582, 80, 891], [582, -80, 459], [582, 80, 459], [582, -80, 49], [582, 80, 49]]
        rot: [0, 90, 0]
        explode: [220, 0, 0]
        backoff: 60
    inset: screw
  - main: left_side
    pose: [90, 0, 0]
    view: [-60, 36]
    turn: true
    add:
      - {part: back_panel, explode: [0, 130, 0]}
      - part: nail
        at: [[-9, 156, 150], [-9, 156, 450], [-9, 156, 750], [573, 156, 150], [573, 156, 450], [573, 156, 750],
             [282, 156, 891], [282, 156, 49]]
        rot: [-90, 0, 0]
        explode: [0, 130, 0]
        backoff: 50
    inset: nail
