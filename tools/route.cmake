# camploc route: routes and the camp map with the route.
target_sources(camploc PRIVATE camploc/route_commands.cpp)
# The camp map drawing shared by the route and replay report PNGs.
target_sources(camploc PRIVATE camploc/camp_map_drawing.cpp)
