# camploc::site: what a camp is: the site description (places, tags, extents,
# graph), geodesy (site frame <-> WGS84, UTM/UPS, true heading), safe routes
# and guidance geometry, and the map file container every stage stores its
# sections in.
camploc_add_library(site
    SOURCES src/site.cpp src/geodesy.cpp src/route.cpp src/map_file.cpp
    PUBLIC_DEPS camploc::core PkgConfig::GEOGRAPHICLIB opencv_core
    PRIVATE_DEPS opencv_imgproc)
