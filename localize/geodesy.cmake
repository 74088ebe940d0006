# Geodesy: site frame <-> WGS84, UTM/UPS, true and grid heading (issue 5).
target_sources(camploc_localize PRIVATE src/geodesy.cpp)
target_link_libraries(camploc_localize PUBLIC PkgConfig::GEOGRAPHICLIB)
