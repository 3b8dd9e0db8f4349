# The product's 3D description for `atsg sim` (written by `atsg synth`): shapes in metres, each
# mesh collided as its convex hull; slots are the instances' poses in the finished product.
schema: atsg-geometry/1
product: steel-rack
scale: 0.16
parts:
  shelf:
  - {mesh: meshes/shelf-0-0.obj}
  post:
  - {mesh: meshes/post-0-0.obj}
  foot:
  - {mesh: meshes/foot-0-0.obj}
  bolt:
  - {mesh: meshes/bolt-0-0.obj}
  - {mesh: meshes/bolt-0-1.obj}
slots:
- id: shelf.0
  type: shelf
  pos: [0.0, 0.0, 0.0]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: null
  build: [0.5, -0.5, 0.5, -0.5]
- id: post.0
  type: post
  pos: [-0.296, -0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: shelf.0
- id: post.1
  type: post
  pos: [0.296, -0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: shelf.0
- id: post.2
  type: post
  pos: [-0.296, 0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: shelf.0
- id: post.3
  type: post
  pos: [0.296, 0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, 1.0]
  parent: shelf.0
- id: bolt.0
  type: bolt
  pos: [0.311, -0.128, -0.455]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.1
  type: bolt
  pos: [0.311, 0.128, -0.455]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.2
  type: bolt
  pos: [-0.311, -0.128, -0.455]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.3
  type: bolt
  pos: [-0.311, 0.128, -0.455]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: foot.0
  type: foot
  pos: [-0.296, -0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: shelf.0
- id: foot.1
  type: foot
  pos: [0.296, -0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: shelf.0
- id: foot.2
  type: foot
  pos: [-0.296, 0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: shelf.0
- id: foot.3
  type: foot
  pos: [0.296, 0.128, -0.54]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, 0.0, -1.0]
  parent: shelf.0
- id: shelf.1
  type: shelf
  pos: [0.0, 0.0, 0.99]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: shelf.0
- id: bolt.4
  type: bolt
  pos: [0.311, -0.128, 0.535]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.5
  type: bolt
  pos: [0.311, 0.128, 0.535]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.6
  type: bolt
  pos: [-0.311, -0.128, 0.535]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.7
  type: bolt
  pos: [-0.311, 0.128, 0.535]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: shelf.2
  type: shelf
  pos: [0.0, 0.0, 0.33]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: shelf.0
- id: bolt.8
  type: bolt
  pos: [0.311, -0.128, -0.125]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.9
  type: bolt
  pos: [0.311, 0.128, -0.125]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.10
  type: bolt
  pos: [-0.311, -0.128, -0.125]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.11
  type: bolt
  pos: [-0.311, 0.128, -0.125]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: shelf.3
  type: shelf
  pos: [0.0, 0.0, 0.66]
  quat: [1.0, 0.0, 0.0, 0.0]
  axis: [0.0, -1.0, 0.0]
  parent: shelf.0
- id: bolt.12
  type: bolt
  pos: [0.311, -0.128, 0.205]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.13
  type: bolt
  pos: [0.311, 0.128, 0.205]
  quat: [0.707107, 0.0, 0.707107, 0.0]
  axis: [1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.14
  type: bolt
  pos: [-0.311, -0.128, 0.205]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
- id: bolt.15
  type: bolt
  pos: [-0.311, 0.128, 0.205]
  quat: [0.707107, 0.0, -0.707107, 0.0]
  axis: [-1.0, 0.0, 0.0]
  parent: shelf.0
mates:
- [bolt.0, post.1]
- [bolt.0, shelf.0]
- [bolt.1, post.3]
- [bolt.1, shelf.0]
- [bolt.10, post.0]
- [bolt.10, shelf.2]
- [bolt.11, post.2]
- [bolt.11, shelf.2]
- [bolt.12, post.1]
- [bolt.12, shelf.3]
- [bolt.13, post.3]
- [bolt.13, shelf.3]
- [bolt.14, post.0]
- [bolt.14, shelf.3]
- [bolt.15, post.2]
- [bolt.15, shelf.3]
- [bolt.2, post.0]
- [bolt.2, shelf.0]
- [bolt.3, post.2]
- [bolt.3, shelf.0]
- [bolt.4, post.1]
- [bolt.4, shelf.1]
- [bolt.5, post.3]
- [bolt.5, shelf.1]
- [bolt.6, post.0]
- [bolt.6, shelf.1]
- [bolt.7, post.2]
- [bolt.7, shelf.1]
- [bolt.8, post.1]
- [bolt.8, shelf.2]
- [bolt.9, post.3]
- [bolt.9, shelf.2]
- [foot.0, post.0]
- [foot.1, post.1]
- [foot.2, post.2]
- [foot.3, post.3]
