# The product's 3D description for `atsg sim` (written by `atsg synth`): shapes in metres, each
# mesh collided as its convex hull; slots are the instances' poses in the finished product.
schema: atsg-geometry/1
product: color-box
scale: 0.3
parts:
  side_panel:
  - {mesh: meshes/side_panel-0-0.obj}
  top_board:
  - {mesh: meshes/top_board-0-0.obj}
  bottom_board:
  - {mesh: meshes/bottom_board-0-0.obj}
  back_panel:
  - {mesh: meshes/back_panel-0-0.obj}
  drawer_front:
  - {mesh: meshes/drawer_front-0-0.obj}
  drawer_side:
  - {mesh: meshes/drawer_side-0-0.obj}
  drawer_bottom:
  - {mesh: meshes/drawer_bottom-0-0.obj}
  drawer_back:
  - {mesh: meshes/drawer_back-0-0.obj}
  handle:
  - {mesh: meshes/handle-0-0.obj}
  dowel:
  - {mesh: meshes/dowel-0-0.obj}
  cam_lock:
  - {mesh: meshes/cam_lock-0-0.obj}
  screw:
  - {mesh: meshes/screw-0-0.obj}
  - {mesh: meshes/screw-0-1.obj}
  - {mesh: meshes/screw-0-2.obj}
  - {mesh: meshes/screw-0-3.obj}
  nail:
  - {mesh: meshes/nail-0-0.obj}
  - {mesh: meshes/nail-0-1.obj}
slots:
- id: side_panel.0
  type: side_panel
  pos: [0.0, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: null
  build: [0.0, 1.0, 0.0, 0.0]
- id: dowel.0
  type: dowel
  pos: [-0.177, -0.1, 0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: dowel.1
  type: dowel
  pos: [-0.177, 0.1, 0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: dowel.2
  type: dowel
  pos: [-0.177, -0.1, -0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: dowel.3
  type: dowel
  pos: [-0.177, 0.1, -0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: top_board.0
  type: top_board
  pos: [0.0, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: bottom_board.0
  type: bottom_board
  pos: [0.0, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: cam_lock.0
  type: cam_lock
  pos: [-0.1425, -0.09, -0.09]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, -0.0, -1.0]
  parent: side_panel.0
- id: cam_lock.1
  type: cam_lock
  pos: [-0.1425, 0.09, -0.09]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, -0.0, -1.0]
  parent: side_panel.0
- id: dowel.4
  type: dowel
  pos: [0.147, -0.1, 0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: dowel.5
  type: dowel
  pos: [0.147, 0.1, 0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: dowel.6
  type: dowel
  pos: [0.147, -0.1, -0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: dowel.7
  type: dowel
  pos: [0.147, 0.1, -0.0825]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: side_panel.1
  type: side_panel
  pos: [0.345, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: side_panel.0
- id: cam_lock.2
  type: cam_lock
  pos: [0.1425, -0.09, -0.09]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, -0.0, -1.0]
  parent: side_panel.0
- id: cam_lock.3
  type: cam_lock
  pos: [0.1425, 0.09, -0.09]
  quat: [0.0, 1.0, 0.0, 0.0]
  axis: [0.0, -0.0, -1.0]
  parent: side_panel.0
- id: back_panel.0
  type: back_panel
  pos: [0.0, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.0
  type: nail
  pos: [-0.1725, 0.154, -0.045]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.1
  type: nail
  pos: [-0.1725, 0.154, 0.045]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.2
  type: nail
  pos: [0.1725, 0.154, -0.045]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.3
  type: nail
  pos: [0.1725, 0.154, 0.045]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.4
  type: nail
  pos: [-0.0825, 0.154, 0.0825]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.5
  type: nail
  pos: [0.0825, 0.154, 0.0825]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.6
  type: nail
  pos: [-0.0825, 0.154, -0.0825]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: nail.7
  type: nail
  pos: [0.0825, 0.154, -0.0825]
  quat: [0.707107, -0.707107, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: side_panel.0
- id: drawer_front.0
  type: drawer_front
  pos: [0.0, -0.015, -0.07]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: side_panel.0
  build: [0.0, 1.0, 0.0, 0.0]
- id: drawer_side.0
  type: drawer_side
  pos: [-0.1555, -0.015, -0.07]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: drawer_front.0
- id: drawer_side.1
  type: drawer_side
  pos: [0.1555, -0.015, -0.07]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: drawer_front.0
- id: screw.0
  type: screw
  pos: [0.163, -0.142, -0.025]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: drawer_front.0
- id: screw.1
  type: screw
  pos: [0.163, -0.142, 0.025]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: drawer_front.0
- id: screw.2
  type: screw
  pos: [-0.163, -0.142, -0.025]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: drawer_front.0
- id: screw.3
  type: screw
  pos: [-0.163, -0.142, 0.025]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: drawer_front.0
- id: drawer_bottom.0
  type: drawer_bottom
  pos: [0.0, -0.015, -0.07]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 1.0, 0.0]
  parent: drawer_front.0
- id: drawer_back.0
  type: drawer_back
  pos: [0.0, -0.015, -0.07]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: drawer_front.0
- id: screw.4
  type: screw
  pos: [0.163, 0.1125, 0.005]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: drawer_front.0
- id: screw.5
  type: screw
  pos: [-0.163, 0.1125, 0.005]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: drawer_front.0
- id: handle.0
  type: handle
  pos: [0.0, -0.015, -0.07]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: drawer_front.0
- id: screw.6
  type: screw
  pos: [-0.045, -0.168, 0.0]
  quat: [0.707107, 0.707107, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: drawer_front.0
- id: screw.7
  type: screw
  pos: [0.045, -0.168, 0.0]
  quat: [0.707107, 0.707107, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: drawer_front.0
mates:
- [back_panel.0, nail.0]
- [back_panel.0, nail.1]
- [back_panel.0, nail.2]
- [back_panel.0, nail.3]
- [back_panel.0, nail.4]
- [back_panel.0, nail.5]
- [back_panel.0, nail.6]
- [back_panel.0, nail.7]
- [bottom_board.0, cam_lock.0]
- [bottom_board.0, cam_lock.1]
- [bottom_board.0, cam_lock.2]
- [bottom_board.0, cam_lock.3]
- [bottom_board.0, dowel.2]
- [bottom_board.0, dowel.3]
- [bottom_board.0, dowel.6]
- [bottom_board.0, dowel.7]
- [bottom_board.0, nail.6]
- [bottom_board.0, nail.7]
- [dowel.0, side_panel.0]
- [dowel.0, top_board.0]
- [dowel.1, side_panel.0]
- [dowel.1, top_board.0]
- [dowel.2, side_panel.0]
- [dowel.3, side_panel.0]
- [dowel.4, side_panel.1]
- [dowel.4, top_board.0]
- [dowel.5, side_panel.1]
- [dowel.5, top_board.0]
- [dowel.6, side_panel.1]
- [dowel.7, side_panel.1]
- [drawer_back.0, screw.4]
- [drawer_back.0, screw.5]
- [drawer_front.0, screw.0]
- [drawer_front.0, screw.1]
- [drawer_front.0, screw.2]
- [drawer_front.0, screw.3]
- [drawer_front.0, screw.6]
- [drawer_front.0, screw.7]
- [drawer_side.0, screw.2]
- [drawer_side.0, screw.3]
- [drawer_side.0, screw.5]
- [drawer_side.1, screw.0]
- [drawer_side.1, screw.1]
- [drawer_side.1, screw.4]
- [handle.0, screw.6]
- [handle.0, screw.7]
- [nail.0, side_panel.0]
- [nail.1, side_panel.0]
- [nail.2, side_panel.1]
- [nail.3, side_panel.1]
- [nail.4, top_board.0]
- [nail.5, top_board.0]
