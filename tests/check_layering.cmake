# Fails when a module includes a module it must not depend on (ARCHITECTURE.md, "Layers"):
#   core/ includes no other module; io/, sim/ and perception/ include only core/ (and themselves);
#   sim's physics/ and render/ are its leaves: each includes only itself and core/ (never a rig's
#   or the scene's config); bench/ includes core, io, sim (never sim/physics/) and perception, never
#   experiments/; tools/ never includes bench/ or experiments/; benchmarks/ include the modules
#   and bench/, never experiments/; the rooms of bench/ and of experiments/ include only the rooms
#   below them; Bullet, GL/OSMesa, GLM, tinygltf and yaml-cpp appear in no public header.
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
check_only(tools "^silbench/(core|io|sim|perception)/" "tools never include bench or experiments")
check_only(bench "^silbench/(core|io|perception|bench)/|^silbench/sim/[a-z_]+\\.h$|^silbench/sim/render/"
           "bench reaches sim through its rigs and stage (sim/*.h), never sim/physics/, and never experiments")
check_only(benchmarks "^silbench/(core|io|sim|perception|bench)/"
           "benchmarks link the modules and the bench library, not the CLI's code")

# The rooms inside bench/ and experiments/ (ARCHITECTURE.md, "Rooms"), lowest first: a room
# includes only the rooms of its module listed for it (and itself; experiments' rooms also the top-level
# build_info.h and all of bench/, the module below). bench's scene/ composes the edge device's
# config (loop/edge_device.h) and the metrics' distractor thresholds, and takes nothing else from
# the rooms above it. A job never includes another job: jobs/X_job.* include of jobs/ only
# jobs/X_job.h.
function(check_room module room allowed_rooms)
  set(pattern "^silbench/(core|io|sim|perception)/")
  if(module STREQUAL "experiments")
    string(APPEND pattern "|^silbench/bench/|^silbench/experiments/build_info\\.h$")
  endif()
  foreach(r ${room} ${allowed_rooms})
    string(APPEND pattern "|^silbench/${module}/${r}/")
  endforeach()
  foreach(extra ${ARGN})
    string(APPEND pattern "|^silbench/${module}/${extra}$")
  endforeach()
  set(all_allowed ${allowed_rooms} ${ARGN})
  string(REPLACE ";" ", " allowed_text "${all_allowed}")
  set(what "${module}/${room} may include of ${module}/ only: ${allowed_text}")
  check_only(${module}/include/silbench/${module}/${room} "${pattern}" "${what}")
  check_only(${module}/src/${room} "${pattern}" "${what}")
  set(violations "${violations}" PARENT_SCOPE)
endfunction()
check_room(bench metrics "")
check_room(bench scene "metrics" loop/edge_device.h)
check_room(bench loop "scene;metrics")
check_room(experiments workers "")
check_room(experiments formats "")
check_room(experiments report "formats")
check_room(experiments sweep "formats;report;workers")
check_room(experiments calibrate "formats;report;sweep;workers")
check_room(experiments dataset "formats;report;workers")
check_room(experiments jobs "formats;report;workers")
check_room(experiments check "formats;report;sweep;jobs;workers")
file(GLOB_RECURSE job_files "${SOURCE_DIR}/experiments/src/jobs/*.cc"
     "${SOURCE_DIR}/experiments/include/silbench/experiments/jobs/*.h")
foreach(f ${job_files})
  get_filename_component(stem "${f}" NAME_WE)
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"silbench/experiments/jobs/")
  foreach(l ${lines})
    if(NOT l MATCHES "\"silbench/experiments/jobs/${stem}\\.h\"")
      list(APPEND violations "${f}: ${l}  (a job never includes another job)")
    endif()
  endforeach()
endforeach()
# Nothing of experiments/ reaches into sim's physics: the rigs and the litchi stage own it.
check_only(experiments "^silbench/(core|io|perception|bench|experiments)/|^silbench/sim/[a-z_]+\\.h$|^silbench/sim/render/"
           "experiments/ reaches sim through its rigs and stage (sim/*.h), never sim/physics/")

# Third-party types stay inside: no public header of any module names them.
foreach(mod core io sim perception bench experiments)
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
