# A single-arm robot cell (atsg plan --cell): one arm with a gripper and a wrench (and the screwdriver,
# driver, hex key, mallet and hammer the bundled and generated products need) on a tool changer. Times are in
# seconds; the same motions and durations as dual-arm.yaml, so the two compare directly.
cell: single-arm
holding: fixture        # one arm cannot hold and join at once: the main assembly sits in a fixture
tool_change: 5.0
arms:
  - {name: arm, tools: [gripper, wrench, screwdriver, driver, hex_key, mallet, hammer], start_tool: gripper}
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
scene:                  # the cell in 3D, for atsg sim (atsg.sim.scene): metres and degrees, world z up
  robot: ur3e           # kinematically a UR3e (UR's DH table and limits), drawn as capsules
  arms:
    arm: {base: [0.0, 0.0, 0.0], yaw: 0, home: [0, -90, 90, -90, -90, 0]}
  tool_changer: {arm: [-0.05, -0.25, 0.12]}
  tools: {gripper: 0.10, wrench: 0.11, screwdriver: 0.12, driver: 0.12, hex_key: 0.10, mallet: 0.11, hammer: 0.11}
  stations: [[0.25, -0.08, 0.09], [0.25, 0.08, 0.14]]   # x, y, pedestal height; the product's root first
  # Filled in turn; the last two, farther out, for products with many parts (all within the arm's reach).
  trays: {regions: [[[0.12, 0.165], [0.33, 0.27]], [[0.12, -0.27], [0.33, -0.175]],
                    [[0.02, 0.285], [0.33, 0.38]], [[0.12, -0.38], [0.33, -0.285]]], height: 0.03, gap: 0.025}
