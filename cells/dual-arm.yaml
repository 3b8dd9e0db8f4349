# A dual-arm robot cell (atsg plan --cell): two arms, each with its own gripper and wrench (and the
# screwdriver, driver, hex key, mallet and hammer the bundled and generated products need) on a tool changer.
# Times are in seconds.
# An arm may carry any tool it lists, one at a time.
cell: dual-arm
holding: fixture        # fixture: the main assembly sits in a fixture, any free arm works on it;
                        # arm: a second arm holds it (with the holding hand's tool) while a part is joined
tool_change: 5.0        # unmount one tool and mount another at the tool changer
arms:
  - {name: left,  tools: [gripper, wrench, screwdriver, driver, hex_key, mallet, hammer], start_tool: gripper}
  - {name: right, tools: [gripper, wrench, screwdriver, driver, hex_key, mallet, hammer], start_tool: wrench}
durations:
  pick: 1.5             # approach and grasp the part (or the sub-assembly)
  move: 2.0             # carry it to the main assembly
  release: 0.5          # let go and retract
motions:                # the motion itself; a mapping gives per-part-type overrides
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
  arms:                 # facing each other across the table
    left:  {base: [0.0, 0.0, 0.0], yaw: 0, home: [0, -90, 90, -90, -90, 0]}
    right: {base: [0.5, 0.0, 0.0], yaw: 180, home: [0, -90, 90, -90, -90, 0]}
  tool_changer: {left: [-0.05, -0.25, 0.12], right: [0.55, 0.25, 0.12]}
  tools: {gripper: 0.10, wrench: 0.11, screwdriver: 0.12, driver: 0.12, hex_key: 0.10, mallet: 0.11, hammer: 0.11}
  stations: [[0.25, -0.08, 0.09], [0.25, 0.08, 0.14]]   # x, y, pedestal height; the product's root first
  # Tray regions, filled in turn: the first two beside the stations, then for products of many parts (the
  # steel rack, the colour box) two behind them and two beside the arms; every one within both arms' reach.
  trays: {regions: [[[0.15, 0.165], [0.35, 0.28]], [[0.15, -0.28], [0.35, -0.175]],
                    [[0.15, 0.295], [0.35, 0.40]], [[0.15, -0.40], [0.35, -0.295]],
                    [[0.355, 0.10], [0.465, 0.28]], [[0.035, -0.28], [0.145, -0.10]]], height: 0.03, gap: 0.025}
