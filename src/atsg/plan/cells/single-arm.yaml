# A single-arm robot cell (atsg plan --cell): one arm with a gripper and a wrench (and the screwdriver,
# driver, mallet and hammer the bundled and generated products need) on a tool changer. Times are in
# seconds; the same motions and durations as dual-arm.yaml, so the two compare directly.
cell: single-arm
holding: fixture        # one arm cannot hold and join at once: the main assembly sits in a fixture
tool_change: 5.0
arms:
  - {name: arm, tools: [gripper, wrench, screwdriver, driver, mallet, hammer], start_tool: gripper}
durations:
  pick: 1.5
  move: 2.0
  release: 0.5
motions:
  place: 3.0
  screw: 6.0
  insert: {default: 4.0, parts: {caster: 2.5, seat: 6.0, dowel: 2.0}}
  lock: 3.0
  nail: 2.0
  slide: 3.0
  tap: 2.0
  press: 2.0            # push a glide or cap home by hand
