# Fails when a module includes a module it must not depend on (ARCHITECTURE.md, "Layers"):
#   core/ includes no other module; io/, sim/ and perception/ include only core/ (and themselves);
#   sim's physics/ and render/ are its leaves: each includes only itself and core/ (never a rig's
#   or the scene's config); tools/ never includes experiments/; bench/ includes of experiments/
#   only its scene library (scene/); Bullet, GL/OSMesa, GLM, tinygltf and yaml-cpp appear in no
#   public header.
set(violations "")

# Every `#include "silbench/..."` of the files under `dir` must match `allowed_regex`.
function(check_only dir allowed_regex what)
  file(GLOB_RECURSE files "${SOURCE_DIR}/${dir}/*.h" "${SOURCE_DIR}/${dir}/*.cc")
  foreach(f ${files})
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"silbench/")
    foreach(l ${lines})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" header "${l}")
      if(NOT header MATCHES "${allowed_regex}")
        list(APPEND violations "${f}: ${l}  (${what})")
      endif()
    endforeach()
  endforeach()
  set(violations "${violations}" PARENT_SCOPE)
endfunction()

check_only(core "^silbench/core/" "core depends on nothing")
check_only(io "^silbench/(core|io)/" "io depends on core only")
check_only(sim "^silbench/(core|sim)/" "sim depends on core only")
check_only(perception "^silbench/(core|perception)/" "perception never sees sim or ground truth")
foreach(part physics render)
  check_only(sim/include/silbench/sim/${part} "^silbench/(core|sim/${part})/"
             "sim/${part} includes only itself and core, never a rig's or the scene's config")
  check_only(sim/src/${part} "^silbench/(core|sim/${part})/"
             "sim/${part} includes only itself and core, never a rig's or the scene's config")
endforeach()
check_only(tools "^silbench/(core|io|sim|perception)/" "tools never include experiments")
check_only(bench "^silbench/(core|io|sim|perception|experiments/scene)/"
           "bench links the modules and the scene library, not the CLI's code")

# Third-party types stay inside: no public header of any module names them.
foreach(mod core io sim perception experiments)
  file(GLOB_RECURSE headers "${SOURCE_DIR}/${mod}/include/*.h")
  foreach(f ${headers})
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include")
    foreach(l ${lines})
      if(l MATCHES "(btBullet|Bullet[A-Za-z]*/|GL/|EGL/|glm/|tiny_gltf|yaml-cpp)")
        list(APPEND violations "${f}: ${l}  (third-party type in a public header)")
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations)
  string(REPLACE ";" "\n" msg "${violations}")
  message(FATAL_ERROR "Module layering violated:\n${msg}")
endif()
message(STATUS "module layering holds")
