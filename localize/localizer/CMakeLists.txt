# camploc::localizer: what the daemon runs: the map (site, topological and
# geometric models read and checked together).
camploc_add_library(localizer
    SOURCES src/site_map.cpp
    PUBLIC_DEPS camploc::site camploc::topological camploc::geometric)
