# camploc::localizer: what the daemon runs: the map (site, topological and
# geometric models read and checked together) and the Localizer that runs
# both stages on a frame and gives the pose to publish.
camploc_add_library(localizer
    SOURCES src/site_map.cpp src/localizer.cpp src/pose_tracker.cpp
    PUBLIC_DEPS camploc::site camploc::topological camploc::geometric)
