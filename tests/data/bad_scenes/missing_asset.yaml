targets:
  asset: no_such_tube.gltf
