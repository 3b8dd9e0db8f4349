# The paper's colour box (examples/color-box): a small storage box with one drawer, in the steps of its
# manual, the box and the drawer built upside down (so that the bottom board, placed after the top one, and
# the cam locks, in the bottom board's outer face, come from above; the manual draws the drawer's steps 6 and
# 7 the right way up, which changes nothing in 3D: an assembly is built as its first step shows it):
#   1 4 dowels pressed into the left side panel      2 top and bottom boards onto them, 2 cam locks
#   3 4 dowels pressed into the boards' other ends    4 the right side panel, 2 cam locks
#   5 the two drawer sides onto the drawer front, 4 screws   6 the drawer bottom slid into its grooves, the
#   drawer back, 2 screws   7 the handle, 2 screws     8 the back panel, 8 nails    9 the drawer slid in
# Sizes: 15 mm boards, a box 360 x 300 x 180 mm outside, a 4 mm hardboard back, 8 x 30 dowels, 15 mm cam
# locks, 3.5 mm screws, 1.6 x 20 nails.
# Frames: the box's is the left side panel's, at the box's centre (so that the box stands centred on its
# fixture): x towards the right panel, y to the back, z up. The drawer's is its own centre, its front
# towards -y, z = 0 the front's lower edge.
product: color-box
steps_per_page: 2
parts:
  side_panel:
    role: body
    rank: 9
    hand: gripper
    aliases: ["SidePanel"]
    shape:
      - {kind: box, size: [15, 300, 180], at: [-172.5, 0, -90]}
  top_board:
    role: body
    rank: 8
    hand: gripper
    shape:
      - {kind: box, size: [330, 300, 15], at: [0, 0, 75]}
  bottom_board:
    role: body
    rank: 7
    hand: gripper
    shape:
      - {kind: box, size: [330, 300, 15], at: [0, 0, -90]}
  back_panel:
    role: body
    rank: 6
    hand: gripper
    shape:
      - {kind: box, size: [360, 4, 180], at: [0, 152, -90]}
  drawer_front:
    role: body
    rank: 5
    hand: gripper
    aliases: ["DF"]
    shape:
      - {kind: box, size: [296, 16, 140], at: [0, -127, 0]}
  drawer_side:
    role: body
    rank: 4
    hand: gripper
    shape:
      - {kind: box, size: [15, 270, 100], at: [0, 0, 20]}
  drawer_bottom:
    role: body
    rank: 3
    hand: gripper
    shape:
      - {kind: box, size: [296, 254, 6], at: [0, 8, 24]}
  drawer_back:
    role: body
    rank: 2
    hand: gripper
    shape:
      - {kind: box, size: [296, 15, 90], at: [0, 127.5, 30]}
  handle:
    role: body
    rank: 1
    hand: gripper
    shape:
      - {kind: box, size: [120, 18, 20], at: [0, -144, 60]}
  dowel:
    role: fastener
    rank: 4
    hand: gripper
    scale: 1.5
    shape:
      - {kind: dowel, diameter: 8, length: 30}
  cam_lock:
    role: fastener
    rank: 3
    hand: driver
    aliases: ["cam"]
    scale: 1.5
    shape:
      - {kind: cylinder, radius: 7.5, height: 12, chamfer: 1, at: [0, 0, -12]}
  screw:
    role: fastener
    rank: 2
    hand: driver
    scale: 1.6
    shape:
      - {kind: screw, diameter: 3.5, length: 25, head: flat, head_diameter: 7, head_height: 2.5, tip: pointed}
  nail:
    role: fastener
    rank: 1
    hand: hammer
    scale: 1.6
    shape:
      - {kind: nail, diameter: 1.6, length: 20, head_diameter: 4}
actions:
  - {main: "*",          part: dowel,         motion: insert}
  - {main: "*",          part: cam_lock,      motion: lock}
  - {main: "*",          part: screw,         motion: screw}
  - {main: "*",          part: nail,          motion: nail}
  - {main: side_panel,   part: "*",           motion: place}
  - {main: side_panel,   part: drawer_front,  motion: insert}
  - {main: drawer_front, part: "*",           motion: place}
  - {main: drawer_front, part: drawer_bottom, motion: slide}
steps:
  - main: side_panel
    pose: [180, 0, 0]
    view: [-60, 40]
    add:
      - part: dowel
        at: [[-177, -100, 82.5], [-177, 100, 82.5], [-177, -100, -82.5], [-177, 100, -82.5]]
        rot: [0, 90, 0]
        backoff: 60
    inset: dowel
  - main: side_panel
    pose: [180, 0, 0]
    view: [-60, 34]
    add:
      - {part: top_board, explode: [160, 0, 0]}
      - {part: bottom_board, explode: [160, 0, 0]}
      - {part: cam_lock, at: [[-142.5, -90, -90], [-142.5, 90, -90]], rot: [180, 0, 0], backoff: 50}
  - main: side_panel
    pose: [180, 0, 0]
    view: [-50, 40]
    add:
      - part: dowel
        at: [[147, -100, 82.5], [147, 100, 82.5], [147, -100, -82.5], [147, 100, -82.5]]
        rot: [0, 90, 0]
        backoff: 60
    focus: [dowel, top_board]
  - main: side_panel
    pose: [180, 0, 0]
    view: [-70, 40]
    add:
      - {part: side_panel, at: [345, 0, 0], explode: [160, 0, 0]}
      - {part: cam_lock, at: [[142.5, -90, -90], [142.5, 90, -90]], rot: [180, 0, 0], backoff: 50}
  - main: drawer_front
    pose: [180, 0, 0]
    view: [-35, 30]
    add:
      - {part: drawer_side, at: [[-155.5, 0, 0], [155.5, 0, 0]], explode: [0, 0, -140]}
      - {part: screw, at: [[163, -127, 45], [163, -127, 95]], rot: [0, 90, 0], backoff: 50}
      - {part: screw, at: [[-163, -127, 45], [-163, -127, 95]], rot: [0, -90, 0], backoff: 50}
  - main: drawer_front
    view: [-90, 55]
    add:
      - {part: drawer_bottom, explode: [0, 260, 0]}
      - {part: drawer_back, explode: [0, 0, -140]}
      - {part: screw, at: [163, 127.5, 75], rot: [0, 90, 0], backoff: 50}
      - {part: screw, at: [-163, 127.5, 75], rot: [0, -90, 0], backoff: 50}
  - main: drawer_front
    view: [-150, 20]
    add:
      - {part: handle, explode: [0, -90, 0]}
      - {part: screw, at: [[-45, -153, 70], [45, -153, 70]], rot: [90, 0, 0], backoff: 50}
    inset: screw
  - main: side_panel
    pose: [180, 0, 0]
    view: [40, 30]
    add:
      - {part: back_panel, explode: [0, 140, 0]}
      - part: nail
        at: [[-172.5, 154, -45], [-172.5, 154, 45], [172.5, 154, -45], [172.5, 154, 45], [-82.5, 154, 82.5],
             [82.5, 154, 82.5], [-82.5, 154, -82.5], [82.5, 154, -82.5]]
        rot: [-90, 0, 0]
        backoff: 50
    inset: nail
  - main: side_panel
    pose: [180, 0, 0]
    view: [-60, 24]
    add:
      - {assembly: drawer_front, at: [0, -15, -70], explode: [0, -260, 0]}
