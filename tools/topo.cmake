# Stage 1 commands: camploc map build/info, camploc eval vpr/topo.
target_sources(camploc PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/camploc/map_commands.cpp
    ${CMAKE_CURRENT_LIST_DIR}/camploc/eval_commands.cpp)
