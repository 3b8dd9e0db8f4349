# A taller rack of the steel rack's kind for the simulation benchmark (57 units): the steel rack's parts
# (same sizes, same frame), ten shelves 110 mm apart (a shoe rack's tiers), the rack lying on its back:
#   1 the bottom shelf takes the four posts and 4 bolts    2 four foot caps
#   3 the top shelf, 4 bolts    4-11 the middle shelves from the bottom up, 4 bolts each
product: tall-rack
steps_per_page: 2
parts:
  shelf:
    role: body
    rank: 3
    hand: gripper
    aliases: ["board"]
    shape:
      - {kind: box, size: [560, 280, 30], at: [0, 0, -470]}
  post:
    role: body
    rank: 2
    hand: gripper
    aliases: ["pole"]
    shape:
      - {kind: box, size: [30, 30, 1090]}
  foot:
    role: body
    rank: 1
    hand: mallet
    shape:
      - {kind: box, size: [36, 36, 24], at: [0, 0, -12]}
  bolt:
    role: fastener
    rank: 1
    hand: wrench
    aliases: ["M6"]
    scale: 1.5
    shape:
      - {kind: screw, diameter: 6, length: 40, head: hex, head_diameter: 10, head_height: 4}
actions:
  - {main: "*",   part: "*",  motion: place}
  - {main: "*",   part: bolt, motion: screw}
  - {main: shelf, part: post, motion: insert}
  - {main: shelf, part: foot, motion: tap}
steps:
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 26]
    add:
      - {part: post, at: [[-296, -128, -540], [296, -128, -540], [-296, 128, -540], [296, 128, -540]],
         explode: [0, 0, 250]}
      - {part: bolt, at: [[311, -128, -455], [311, 128, -455]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -455], [-311, 128, -455]], rot: [0, -90, 0], backoff: 60}
    inset: bolt
  - main: shelf
    pose: [-90, 0, -90]
    view: [-40, 20]
    add:
      - {part: foot, at: [[-296, -128, -540], [296, -128, -540], [-296, 128, -540], [296, 128, -540]],
         explode: [0, 0, -80]}
    inset: foot
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 990], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 535], [311, 128, 535]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 535], [-311, 128, 535]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 110], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -345], [311, 128, -345]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -345], [-311, 128, -345]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 220], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -235], [311, 128, -235]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -235], [-311, 128, -235]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 330], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -125], [311, 128, -125]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -125], [-311, 128, -125]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 440], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, -15], [311, 128, -15]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, -15], [-311, 128, -15]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 550], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 95], [311, 128, 95]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 95], [-311, 128, 95]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 660], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 205], [311, 128, 205]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 205], [-311, 128, 205]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 770], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 315], [311, 128, 315]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 315], [-311, 128, 315]], rot: [0, -90, 0], backoff: 60}
  - main: shelf
    pose: [-90, 0, -90]
    view: [-58, 30]
    add:
      - {part: shelf, at: [0, 0, 880], explode: [0, -220, 0]}
      - {part: bolt, at: [[311, -128, 425], [311, 128, 425]], rot: [0, 90, 0], backoff: 60}
      - {part: bolt, at: [[-311, -128, 425], [-311, 128, 425]], rot: [0, -90, 0], backoff: 60}
