# The litchi plants and orchard as they were before issue 34's point 1 made them real: a reference
# to measure what the plants' look does. Fruits are spheres with fruit.gltf's one skin in their
# class colour (half-mature fruit ochre), the rachis a thin grey stem, the orchard's ground and
# sky flat colours with no sun on the sky, and the tree the straight poles with scattered leaves.
#
#   silbench preposition scenes/litchi_orchard.yaml --set-file scenes/reference/litchi_reference_plants.yaml ...
set:
  look: reference
  orchard.tree: sticks
