add_library(polydem_core
  geometry/convex_polygon.cpp
  geometry/overlap.cpp
  broadphase/candidate_pairs.cpp
  world/world.cpp
  world/world_serialization.cpp
  scenario/packing.cpp
  scenario/bed.cpp
)
add_library(polydem::core ALIAS polydem_core)
target_include_directories(polydem_core PUBLIC
  ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(polydem_core PUBLIC polydem::options)
